#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "clearbag/core/angles.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/contour_geometry.hpp"

using namespace clearbag;
using namespace clearbag::vision;

namespace {
// Pixels of a rasterised line through (200, 200) at image angle theta (counter-clockwise on
// screen).
std::vector<cv::Point> line_points(double theta, double length = 300.0) {
  cv::Mat m(400, 400, CV_8UC1, cv::Scalar(0));
  const cv::Point2d d(std::cos(theta), -std::sin(theta));
  const cv::Point2d c(200, 200);
  cv::line(m, c - 0.5 * length * d, c + 0.5 * length * d, cv::Scalar(255), 1);
  std::vector<cv::Point> pts;
  cv::findNonZero(m, pts);
  return pts;
}
}  // namespace

TEST(PrincipalAxis, VerticalLineGivesHalfPi) {
  std::vector<cv::Point> pts;
  for (int v = 0; v < 100; ++v) pts.emplace_back(17, v);
  const auto theta = principal_axis_angle(pts);
  ASSERT_TRUE(theta);
  EXPECT_NEAR(*theta, kPi / 2, 1e-12);
}

TEST(PrincipalAxis, HorizontalLineGivesZero) {
  std::vector<cv::Point> pts;
  for (int u = 0; u < 100; ++u) pts.emplace_back(u, 5);
  const auto theta = principal_axis_angle(pts);
  ASSERT_TRUE(theta);
  EXPECT_NEAR(undirected_angle_distance(*theta, 0.0), 0.0, 1e-12);
}

TEST(PrincipalAxis, RecoversTheAngleOfRasterisedLinesCounterClockwiseOnScreen) {
  for (int deg = 0; deg < 180; deg += 7) {
    const double theta = deg_to_rad(deg);
    const auto est = principal_axis_angle(line_points(theta));
    ASSERT_TRUE(est) << deg;
    EXPECT_LT(rad_to_deg(undirected_angle_distance(*est, theta)), 0.5)
        << "line at " << deg << " deg";
    EXPECT_GE(*est, 0.0);
    EXPECT_LT(*est, kPi);
  }
}

TEST(PrincipalAxis, AgreesWithOpenCvFitLineOnRandomClouds) {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double a = std::uniform_real_distribution<double>(0.0, kPi)(rng);
    std::vector<cv::Point> pts;
    for (int i = 0; i < 200; ++i) {
      const double t = 40.0 * n(rng), s = 4.0 * n(rng);
      pts.emplace_back(static_cast<int>(std::lround(300 + t * std::cos(a) - s * std::sin(a))),
                       static_cast<int>(std::lround(300 + t * std::sin(a) + s * std::cos(a))));
    }
    cv::Vec4f line;
    cv::fitLine(pts, line, cv::DIST_L2, 0, 0.01,
                0.01);  // total least squares, (du, dv) in image axes
    const double reference = wrap_half_turn(std::atan2(-line[1], line[0]));
    const auto est = principal_axis_angle(pts);
    ASSERT_TRUE(est);
    EXPECT_LT(undirected_angle_distance(*est, reference), 1e-3) << "trial " << trial;
  }
}

TEST(PrincipalAxis, RejectsCoincidentPoints) {
  EXPECT_FALSE(principal_axis_angle({}));
  EXPECT_FALSE(principal_axis_angle({{3, 4}}));
  EXPECT_FALSE(principal_axis_angle({{3, 4}, {3, 4}, {3, 4}}));
}

TEST(ContourStats, RectangleHasItsCentreAreaAndPerimeter) {
  const std::vector<cv::Point> rect{{10, 20}, {110, 20}, {110, 40}, {10, 40}};
  const auto s = contour_stats(rect);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->centroid_px.x(), 60.0, 1e-9);
  EXPECT_NEAR(s->centroid_px.y(), 30.0, 1e-9);
  EXPECT_NEAR(s->area_px2, 2000.0, 1e-9);
  EXPECT_NEAR(s->perimeter_px, 240.0, 1e-9);
}

TEST(ContourStats, SkipsZeroAreaContourThatTheOriginalDividedBy) {
  // A 1-px-wide edge as findContours returns it: traced out and back, enclosing no area.
  std::vector<cv::Point> there_and_back;
  for (int u = 0; u <= 50; ++u) there_and_back.emplace_back(u, 7);
  for (int u = 49; u > 0; --u) there_and_back.emplace_back(u, 7);
  EXPECT_FALSE(contour_stats(there_and_back));
  EXPECT_FALSE(contour_stats({{1, 1}, {2, 2}}));  // too few points
}

TEST(RankByBallClearance, OrdersQualifyingContoursBySmallestPositiveClearance) {
  const Ball ball{{100.0, 100.0}, 10.0};
  auto stats_at = [](double u, double v, double perimeter) {
    ContourStats s;
    s.centroid_px = {u, v};
    s.perimeter_px = perimeter;
    return std::optional<ContourStats>(s);
  };
  const std::vector<std::optional<ContourStats>> stats{
      stats_at(150, 100, 300),  // clearance 39
      stats_at(105, 100, 300),  // inside 1.1 r: clearance negative, excluded
      stats_at(100, 125, 300),  // clearance 14: best
      std::nullopt,             // degenerate
      stats_at(100, 112, 150),  // too short
      stats_at(130, 100, 201),  // clearance 19
  };
  const auto ranking = rank_by_ball_clearance(stats, ball, 200.0, 1.1);
  ASSERT_EQ(ranking.size(), 3u);
  EXPECT_EQ(ranking[0].contour_index, 2);
  EXPECT_EQ(ranking[1].contour_index, 5);
  EXPECT_EQ(ranking[2].contour_index, 0);
  EXPECT_NEAR(ranking[0].clearance_px, 25.0 - 11.0, 1e-12);
  EXPECT_NEAR(ranking[0].cost, 1.4, 1e-12);
}

TEST(LargestBlobCircle, FindsTheBiggestDiscAndItsRadius) {
  cv::Mat mask(200, 300, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, {80, 90}, 30, cv::Scalar(255), cv::FILLED);
  cv::circle(mask, {220, 60}, 10, cv::Scalar(255), cv::FILLED);
  std::vector<std::vector<cv::Point>> buf;
  const auto ball = largest_blob_circle(mask, buf);
  ASSERT_TRUE(ball);
  EXPECT_NEAR(ball->centre_px.x(), 80.0, 1.0);
  EXPECT_NEAR(ball->centre_px.y(), 90.0, 1.0);
  EXPECT_NEAR(ball->radius_px, 30.0, 1.5);
  EXPECT_FALSE(largest_blob_circle(cv::Mat(20, 20, CV_8UC1, cv::Scalar(0)), buf));
}

TEST(ScaledOddKernel, IsTheNearestOddSizeAndAtLeastOne) {
  EXPECT_EQ(scaled_odd_kernel(7, 1.0), 7);
  EXPECT_EQ(scaled_odd_kernel(15, 1.0), 15);
  EXPECT_EQ(scaled_odd_kernel(15, 0.25), 3);  // 3.75
  EXPECT_EQ(scaled_odd_kernel(15, 0.5), 7);   // 7.5
  EXPECT_EQ(scaled_odd_kernel(7, 0.1), 1);
  EXPECT_EQ(scaled_odd_kernel(15, 0.0), 1);
  EXPECT_EQ(scaled_odd_kernel(7, 2.0), 15);  // 14 -> nearest odd rounds up
}

TEST(ImagePxScale, FollowsTheCameraModelElseTheWidth) {
  ClassicalConfig c;
  RgbdFrame f;
  f.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_NEAR(image_px_scale(f, c), 64.0 / 1280.0, 1e-12);  // no model: by width
  f.camera_model =
      std::make_shared<ScaleShiftCameraModel>(ScaleShiftCameraModel::paper_data_frame());
  EXPECT_NEAR(image_px_scale(f, c), 0.1, 1e-9);  // 2.2 px/cm of 22 px/cm
  f.color_bgr = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  f.camera_model =
      std::make_shared<ScaleShiftCameraModel>(ScaleShiftCameraModel::paper_full_frame());
  EXPECT_NEAR(image_px_scale(f, c), 1.0, 1e-9);
  c.px_scale = 0.3;
  EXPECT_DOUBLE_EQ(image_px_scale(f, c), 0.3);
}

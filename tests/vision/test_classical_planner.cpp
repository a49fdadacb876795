#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/overlay.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::vision;

namespace {
RgbdFrame with_camera(RgbdFrame f) {
  f.camera_model =
      std::make_shared<ScaleShiftCameraModel>(paper_camera_for_image(f.width(), f.height()));
  return f;
}

RgbdFrame full_frame(const SyntheticScene& s = {}) { return with_camera(draw_synthetic_frame(s)); }

// The scene as the paper's 64x36 data frame sees it: the centre quarter of the full frame,
// reduced by 10 (ball radius 4.5 px, crease 26 px long).
SyntheticScene data_scene(SyntheticScene s = {}) {
  const Eigen::Vector2d corner(32.0, 18.0);
  s = s.scaled(0.1);
  s.width_px = 64;
  s.height_px = 36;
  s.ball_centre_px -= corner;
  for (auto& c : s.creases) c.centre_px -= corner;
  return s;
}

SyntheticScene scene_with_crease(double theta, Eigen::Vector2d centre = {760.0, 380.0}) {
  SyntheticScene s;
  s.creases[0].theta_image_rad = theta;
  s.creases[0].centre_px = centre;
  return s;
}

std::string describe(const PlanResult& r) {
  if (!r.found()) return "no grasp (" + r.no_grasp_reason + ")";
  return "(" + std::to_string(r.best().uv_px.x()) + ", " + std::to_string(r.best().uv_px.y()) +
         ") theta " + std::to_string(r.best().theta_image_rad);
}

bool same_choice(const PlanResult& a, const PlanResult& b, double tol_px) {
  if (a.found() != b.found()) return false;
  if (!a.found()) return a.no_grasp_reason == b.no_grasp_reason;
  return (a.best().uv_px - b.best().uv_px).norm() <= tol_px &&
         undirected_angle_distance(a.best().theta_image_rad, b.best().theta_image_rad) <
             deg_to_rad(3);
}

std::string real_dir() { return CLEARBAG_REAL_DATA_DIR; }
}  // namespace

class PlannersOnCreaseAngles : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(PlannersOnCreaseAngles, FindTheCreaseCentreAndAngle) {
  const auto [name, theta] = GetParam();
  auto planner = make_classical_planner(name);
  const RgbdFrame f = full_frame(scene_with_crease(theta));
  const PlanResult r = planner->plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  EXPECT_NEAR(r.best().uv_px.x(), 760.0, 2.0);
  EXPECT_NEAR(r.best().uv_px.y(), 380.0, 2.0);
  EXPECT_LT(rad_to_deg(undirected_angle_distance(r.best().theta_image_rad, theta)), 1.0);
  ASSERT_TRUE(planner->last_detection().ball);
  EXPECT_NEAR(planner->last_detection().ball->centre_px.x(), 600.0, 3.0);
  EXPECT_NEAR(planner->last_detection().ball->radius_px, 45.0, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Angles, PlannersOnCreaseAngles,
                         ::testing::Combine(::testing::Values("classical", "classical-exact",
                                                              "classical-depth"),
                                            ::testing::Values(0.3, 1.0, kPi / 2, 2.5)));

TEST(ClassicalPlanner, VerticalCreaseGivesHalfPi) {
  ClassicalPlanner planner;
  const PlanResult r = planner.plan(full_frame(scene_with_crease(kPi / 2)));
  ASSERT_TRUE(r.found());
  EXPECT_NEAR(r.best().theta_image_rad, kPi / 2, deg_to_rad(0.5));
}

TEST(ClassicalPlanner, ProposalsAreRankedAndMappedThroughTheCameraModel) {
  SyntheticScene s;
  s.creases.push_back({{600.0, 190.0}, 0.2, 240.0, 7.0, 0.0});  // a second, farther crease
  const RgbdFrame f = full_frame(s);
  ClassicalPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_GE(r.proposals.size(), 2u);
  EXPECT_NEAR(r.proposals[0].uv_px.x(), 760.0, 2.0);  // the nearer crease first
  EXPECT_NEAR(r.proposals[1].uv_px.y(), 190.0, 2.0);
  for (std::size_t i = 1; i < r.proposals.size(); ++i)
    EXPECT_GE(*r.proposals[i - 1].score, *r.proposals[i].score);
  for (const auto& p : r.proposals) {
    ASSERT_TRUE(p.pose);
    const Eigen::Vector3d expected = *f.camera_model->pixel_to_world(p.uv_px);
    EXPECT_LT((p.pose->p_WG - expected).norm(), 1e-12);
    // Image v down is -y_W and image u is +x_W, so the yaw equals the on-screen angle.
    EXPECT_LT(undirected_angle_distance(p.pose->theta_rad, p.theta_image_rad), 1e-6);
  }
}

TEST(ClassicalPlanner, NoBallGivesNoGraspWithReason) {
  SyntheticScene s;
  s.draw_ball = false;
  for (const auto& name : classical_planner_names()) {
    const PlanResult r = make_classical_planner(name)->plan(full_frame(s));
    EXPECT_FALSE(r.found()) << name;
    EXPECT_EQ(r.no_grasp_reason, "no_ball") << name;
  }
}

TEST(ClassicalPlanner, TooSmallBallIsRejected) {
  SyntheticScene s;
  s.ball_radius_px = 12.0;  // <= 20 px at 1280x720
  ClassicalExactPlanner planner;
  const PlanResult r = planner.plan(full_frame(s));
  EXPECT_EQ(r.no_grasp_reason, "ball_too_small");
  EXPECT_TRUE(planner.last_detection().rejected_ball);
  EXPECT_FALSE(planner.last_detection().ball);
}

TEST(ClassicalPlanner, NoCreaseGivesNoContour) {
  SyntheticScene s;
  s.creases.clear();
  for (const auto& name : classical_planner_names()) {
    const PlanResult r = make_classical_planner(name)->plan(full_frame(s));
    EXPECT_EQ(r.no_grasp_reason, "no_contour") << name;
  }
}

TEST(ClassicalPlanner, UniformImageGivesNoBall) {
  RgbdFrame f;
  f.color_bgr = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_EQ(ClassicalPlanner().plan(f).no_grasp_reason, "no_ball");
}

TEST(ClassicalPlanner, BadFramesThrowInputError) {
  for (const auto& name : classical_planner_names()) {
    auto planner = make_classical_planner(name);
    RgbdFrame empty;
    EXPECT_THROW(planner->plan(empty), InputError) << name;
    RgbdFrame grey;
    grey.color_bgr = cv::Mat(36, 64, CV_8UC1, cv::Scalar(0));
    EXPECT_THROW(planner->plan(grey), InputError) << name;
    RgbdFrame nan_depth = draw_synthetic_frame(data_scene());
    nan_depth.depth_m.at<float>(3, 4) = std::nanf("");
    EXPECT_THROW(planner->plan(nan_depth), InputError) << name;
    RgbdFrame wrong_size = draw_synthetic_frame(data_scene());
    wrong_size.depth_m = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.f));
    EXPECT_THROW(planner->plan(wrong_size), InputError) << name;
  }
}

TEST(ClassicalPlanner, WorksOnThePapersDataFrames) {
  for (const double theta : {0.4, kPi / 2, 2.2}) {
    SyntheticScene s = scene_with_crease(theta);
    const RgbdFrame f = with_camera(draw_synthetic_frame(data_scene(s)));
    for (const auto& name : classical_planner_names()) {
      auto planner = make_classical_planner(name);
      const PlanResult r = planner->plan(f);
      ASSERT_TRUE(r.found()) << name << " " << r.no_grasp_reason;
      EXPECT_NEAR(planner->last_detection().px_scale, 0.1, 1e-9);
      EXPECT_NEAR(r.best().uv_px.x(), 44.0, 1.0) << name;
      EXPECT_NEAR(r.best().uv_px.y(), 20.0, 1.0) << name;
      EXPECT_LT(rad_to_deg(undirected_angle_distance(r.best().theta_image_rad, theta)), 8.0)
          << name;
    }
  }
}

TEST(ClassicalPlanner, FastAndExactChooseTheSameContourOnRandomSyntheticFrames) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    SyntheticScene s;
    s.seed = 100 + trial;
    s.ball_centre_px = {400 + 400 * U(rng), 250 + 200 * U(rng)};
    s.ball_radius_px = 30 + 30 * U(rng);
    s.creases.clear();
    for (int k = 0; k < 3; ++k) {
      const double a = 2 * kPi * U(rng), d = 2.0 * s.ball_radius_px + 200 * U(rng);
      s.creases.push_back({s.ball_centre_px + d * Eigen::Vector2d(std::cos(a), std::sin(a)),
                           kPi * U(rng), 150 + 200 * U(rng), 4 + 6 * U(rng), 0.0});
    }
    ClassicalPlanner fast;
    ClassicalExactPlanner exact;
    const RgbdFrame full = full_frame(s);
    const PlanResult fa = fast.plan(full), ex = exact.plan(full);
    EXPECT_TRUE(same_choice(fa, ex, 1e-9))
        << "1280x720 trial " << trial << ": fast " << describe(fa) << ", exact " << describe(ex);
    const RgbdFrame small = with_camera(draw_synthetic_frame(data_scene(s)));
    const PlanResult fs = fast.plan(small), es = exact.plan(small);
    EXPECT_TRUE(same_choice(fs, es, 1e-9))
        << "64x36 trial " << trial << ": fast " << describe(fs) << ", exact " << describe(es);
  }
}

TEST(ClassicalPlanner, ReusedBuffersGiveTheSameResultAcrossFrameSizes) {
  ClassicalPlanner reused;
  const RgbdFrame big = full_frame(), small = with_camera(draw_synthetic_frame(data_scene()));
  const PlanResult a1 = reused.plan(big), b1 = reused.plan(small), a2 = reused.plan(big);
  const PlanResult b2 = ClassicalPlanner().plan(small);
  ASSERT_TRUE(a1.found() && b1.found());
  EXPECT_EQ(a1.best().uv_px, a2.best().uv_px);
  EXPECT_EQ(b1.best().uv_px, b2.best().uv_px);
}

TEST(DepthAwarePlanner, PrefersTheRaisedCreaseOverTheNearerFlatOne) {
  SyntheticScene s;
  s.creases = {{{720.0, 360.0}, 1.3, 200.0, 7.0, 0.0},    // near the ball, flat
               {{600.0, 220.0}, 0.2, 240.0, 7.0, 0.05}};  // farther, raised 5 cm
  ASSERT_NEAR(s.missing_depth_fraction, 0.85, 1e-12);     // film mostly without depth
  const RgbdFrame f = full_frame(s);
  const PlanResult classical = ClassicalPlanner().plan(f);
  DepthAwareClassicalPlanner depth_planner;
  const PlanResult depth = depth_planner.plan(f);
  ASSERT_TRUE(classical.found() && depth.found());
  EXPECT_NEAR(classical.best().uv_px.x(), 720.0, 2.0);
  EXPECT_NEAR(depth.best().uv_px.y(), 220.0, 2.0);
  const auto& best = depth_planner.last_detection().ranking.front();
  ASSERT_TRUE(best.height_m);
  EXPECT_GT(*best.height_m, 0.02);
  EXPECT_LT(*best.height_m, 0.06);
}

TEST(DepthAwarePlanner, WithoutDepthReadingsFallsBackToTheClassicalChoice) {
  SyntheticScene s;
  s.creases = {{{720.0, 360.0}, 1.3, 200.0, 7.0, 0.0}, {{600.0, 220.0}, 0.2, 240.0, 7.0, 0.05}};
  RgbdFrame f = full_frame(s);
  const PlanResult classical = ClassicalPlanner().plan(f);
  f.depth_m.setTo(0.f);  // all-zero depth: a valid frame with no readings
  const PlanResult zero = DepthAwareClassicalPlanner().plan(f);
  f.depth_m = cv::Mat();  // no depth image at all
  const PlanResult none = DepthAwareClassicalPlanner().plan(f);
  ASSERT_TRUE(classical.found() && zero.found() && none.found());
  EXPECT_EQ(zero.best().uv_px, classical.best().uv_px);
  EXPECT_EQ(none.best().uv_px, classical.best().uv_px);
}

TEST(DepthHelpers, TableAndWindowHeightIgnoreMissingAndImplausibleReadings) {
  cv::Mat d(40, 40, CV_32FC1, cv::Scalar(0.f));
  std::vector<float> buf;
  EXPECT_FALSE(table_depth_m(d, 0.2, 3.0, 0.75, 3, buf));
  for (int r = 0; r < 40; r += 3)
    for (int c = 0; c < 40; c += 3) d.at<float>(r, c) = 0.5f;
  d.at<float>(20, 20) = 0.45f;
  d.at<float>(21, 21) = 0.45f;
  d.at<float>(19, 19) = 0.45f;
  d.at<float>(18, 18) = 0.05f;  // sensor noise, too near
  const auto table = table_depth_m(d, 0.2, 3.0, 0.75, 3, buf);
  ASSERT_TRUE(table);
  EXPECT_FLOAT_EQ(static_cast<float>(*table), 0.5f);
  const auto h = window_height_m(d, {20.0, 20.0}, 2, *table, 0.2, 3.0, 0.0, 3, buf);
  ASSERT_TRUE(h);
  EXPECT_NEAR(*h, 0.05, 1e-6);
  EXPECT_FALSE(window_height_m(d, {10.0, 10.0}, 0, *table, 0.2, 3.0, 0.25, 3, buf));  // too few
}

TEST(MakeClassicalPlanner, BuildsEachNamedPlannerAndRejectsOthers) {
  for (const auto& name : classical_planner_names())
    EXPECT_EQ(make_classical_planner(name)->name(), name);
  const std::string msg = clearbag::test::input_error([] { make_classical_planner("learned"); });
  EXPECT_NE(msg.find("classical-exact"), std::string::npos) << "'" << msg << "'";
  ClassicalConfig bad;
  bad.canny_high = -1;
  EXPECT_THROW(make_classical_planner("classical", bad), ConfigError);
}

TEST(Overlay, MarksTargetRedAndContoursGreenAndEnlargesSmallFrames) {
  ClassicalExactPlanner planner;
  const RgbdFrame f = full_frame();
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found());
  const cv::Mat ov = draw_overlay(f.color_bgr, planner.last_detection());
  ASSERT_EQ(ov.size(), f.color_bgr.size());
  const cv::Point target(static_cast<int>(std::lround(r.best().uv_px.x())),
                         static_cast<int>(std::lround(r.best().uv_px.y())));
  EXPECT_EQ(ov.at<cv::Vec3b>(target), cv::Vec3b(0, 0, 255));
  const cv::Point on_contour =
      planner.last_detection().contours
          [r.proposals.empty() ? 0 : planner.last_detection().ranking.front().contour_index][0];
  EXPECT_EQ(ov.at<cv::Vec3b>(on_contour), cv::Vec3b(0, 255, 0));

  const RgbdFrame small = with_camera(draw_synthetic_frame(data_scene()));
  planner.plan(small);
  EXPECT_EQ(draw_overlay(small.color_bgr, planner.last_detection()).cols, 640);
  EXPECT_THROW(draw_overlay(cv::Mat(), planner.last_detection()), InputError);
}

TEST(RealFrames, PlannersFindBallAndAgreeOnTheRealDataSet) {
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << "no real frames at " << real_dir();
  ClassicalPlanner fast;
  ClassicalExactPlanner exact;
  DepthAwareClassicalPlanner depth;
  int frames = 0, balls = 0, found = 0, agree = 0;
  for (Session& s : read_sessions(real_dir())) {
    for (RgbdFrame& f : s.frames) {
      f = with_camera(f);  // 64x36: the paper's data frame mapping, px scale 0.1
      const PlanResult a = fast.plan(f), b = exact.plan(f), d = depth.plan(f);
      ++frames;
      balls += exact.last_detection().ball.has_value();
      found += b.found();
      agree += same_choice(a, b, 1e-9);
      EXPECT_EQ(d.found(), a.found());  // the depth variant only re-ranks
    }
  }
  ASSERT_GT(frames, 0);
  EXPECT_EQ(agree, frames) << "fast and exact disagree on " << frames - agree << " of " << frames;
  EXPECT_GE(balls, 0.95 * frames) << balls << " of " << frames;
  EXPECT_GE(found, 0.95 * frames) << found << " of " << frames;
}

TEST(ClassicalPlanner, TinyAndOddSizedFramesGiveNoGraspWithoutCrashing) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(3, 2), cv::Size(8, 8), cv::Size(17, 5)}) {
    RgbdFrame f;
    f.color_bgr = cv::Mat(size, CV_8UC3, cv::Scalar(20, 110, 250));  // all ball-coloured
    f.depth_m = cv::Mat(size, CV_32FC1, cv::Scalar(0.5f));
    for (const auto& name : classical_planner_names()) {
      const PlanResult r = make_classical_planner(name)->plan(with_camera(f));
      EXPECT_FALSE(r.found()) << name << " " << size;
      EXPECT_FALSE(r.no_grasp_reason.empty()) << name << " " << size;
    }
  }
}

TEST(RealFrames, FastPlannerOnEnlargedRealFramesDiffersFromExactOnlyOnNearTies) {
  // The real frames are 64x36, where the fast planner searches the ball at full size. Enlarged 10x
  // (nearest neighbour: a smooth enlargement leaves Canny no edges) to 640x360, the centre quarter
  // at the camera's 22 px/cm, the fast planner searches the ball at 1/2 resolution. Its contours
  // are the exact planner's; its ball is off by a fraction of a pixel, so the two may only differ
  // where the exact planner's best two clearances are that close.
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << "no real frames at " << real_dir();
  ClassicalPlanner fast;
  ClassicalExactPlanner exact;
  const auto camera = std::make_shared<ScaleShiftCameraModel>(
      2200.0, Eigen::Vector2d(320.0, 180.0), Eigen::Vector3d(0.545, 0.086, -0.015), 640, 360);
  int frames = 0, agree = 0, found = 0;
  for (Session& s : read_sessions(real_dir())) {
    for (std::size_t i = 0; i < s.frames.size(); i += 4) {  // neighbours are near-duplicates
      RgbdFrame f;
      cv::resize(s.frames[i].color_bgr, f.color_bgr, cv::Size(640, 360), 0, 0, cv::INTER_NEAREST);
      f.camera_model = camera;
      const PlanResult a = fast.plan(f), b = exact.plan(f);
      ASSERT_NEAR(fast.last_detection().px_scale, 1.0, 1e-9);
      ++frames;
      found += b.found();
      if (same_choice(a, b, 1e-9)) {
        ++agree;
        continue;
      }
      // A disagreement: the fast choice must be (nearly) as good under the exact planner's ball.
      ASSERT_TRUE(a.found() && b.found()) << "session " << s.index << " frame " << i;
      const auto& fast_best = fast.last_detection().ranking.front();
      const auto& ranking = exact.last_detection().ranking;
      const auto it = std::find_if(ranking.begin(), ranking.end(), [&](const RankedContour& rc) {
        return rc.contour_index == fast_best.contour_index;
      });
      ASSERT_NE(it, ranking.end()) << "session " << s.index << " frame " << i;
      std::cout
          << "differs: session " << s.index << " frame " << i
          << ", clearances under the exact ball " << ranking.front().clearance_px
          << " (exact's choice) vs " << it->clearance_px << " (fast's), ball centres "
          << (fast.last_detection().ball->centre_px - exact.last_detection().ball->centre_px).norm()
          << " px apart\n";
      EXPECT_LT(it->clearance_px - ranking.front().clearance_px, 1.0)
          << "session " << s.index << " frame " << i << ": fast " << describe(a) << ", exact "
          << describe(b);
    }
  }
  ASSERT_GT(frames, 0);
  EXPECT_GE(found, 0.9 * frames) << found << " of " << frames;
  EXPECT_GE(agree, 0.95 * frames) << agree << " of " << frames;
  std::cout << "enlarged real frames: " << agree << " of " << frames << " identical, " << found
            << " with a grasp\n";
}

TEST(RealFrames, DepthHelpersSeeTheOpaqueBallRaisedAboveTheTable) {
  // The ball is opaque, so the sensor sees it: a check of the depth variant's sign and units on
  // real data (the film itself is ~85 % without readings).
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << "no real frames at " << real_dir();
  ClassicalPlanner planner;
  const ClassicalConfig c;
  std::vector<float> buf;
  std::vector<double> heights;
  int balls = 0;
  for (Session& s : read_sessions(real_dir())) {
    for (RgbdFrame& f : s.frames) {
      planner.plan(with_camera(f));
      const auto& ball = planner.last_detection().ball;
      if (!ball) continue;
      ++balls;
      const auto table = table_depth_m(f.depth_m, c.depth_min_valid_m, c.depth_max_valid_m,
                                       c.depth_table_quantile, 3, buf);
      if (!table) continue;
      const auto h = window_height_m(f.depth_m, ball->centre_px, 2, *table, c.depth_min_valid_m,
                                     c.depth_max_valid_m, 0.5, 3, buf);
      if (h) heights.push_back(*h);
    }
  }
  ASSERT_GT(balls, 0);
  EXPECT_GE(heights.size(), 0.5 * balls) << heights.size() << " of " << balls;
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double median = heights[heights.size() / 2];
  std::cout << "ball height above the table: median " << median << " m over " << heights.size()
            << " frames\n";
  EXPECT_GT(median, 0.02);  // a 40 mm ping-pong ball on the table, under film
  EXPECT_LT(median, 0.15);
}

// The pinhole model's lens distortion against OpenCV (an independent implementation), its full
// 6-DoF pose, and the paper's scale-shift model scaled to other image sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "clearbag/core/camera_model.hpp"
#include "clearbag/core/errors.hpp"

using namespace clearbag;

namespace {
// A RealSense-like colour camera at 640x480 with noticeable distortion.
const PinholeIntrinsics kK{
    615.0, 612.0, 321.3, 242.7, 640, 480, {0.11, -0.23, 0.0012, -0.0008, 0.09}};

cv::Mat camera_matrix(const PinholeIntrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}
cv::Mat dist(const PinholeIntrinsics& K) {
  return (cv::Mat_<double>(1, 5) << K.distortion[0], K.distortion[1], K.distortion[2],
          K.distortion[3], K.distortion[4]);
}

Eigen::Isometry3d random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(U(rng), U(rng), 1.0 + U(rng));
  return X;
}
}  // namespace

TEST(PinholeDistortion, ProjectionAgreesWithOpenCvProjectPoints) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-0.45, 0.45);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(U(rng), 0.75 * U(rng), 1.0);
  std::vector<cv::Point2d> uv;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(kK), dist(kK), uv);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d ours = kK.project_normalised({pts[i].x, pts[i].y});
    EXPECT_NEAR(ours.x(), uv[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), uv[i].y, 1e-9);
  }
}

TEST(PinholeDistortion, UndistortingAPixelAgreesWithOpenCvUndistortPoints) {
  std::vector<cv::Point2d> px;
  for (int v = 0; v < 480; v += 40)
    for (int u = 0; u < 640; u += 40) px.emplace_back(u + 0.3, v + 0.7);
  std::vector<cv::Point2d> xy;
  // OpenCV's own iteration count is small by default: ask for a converged answer.
  cv::undistortPoints(
      px, xy, camera_matrix(kK), dist(kK), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (std::size_t i = 0; i < px.size(); ++i) {
    const Eigen::Vector2d ours = kK.normalise_pixel({px[i].x, px[i].y});
    EXPECT_NEAR(ours.x(), xy[i].x, 1e-7) << i;
    EXPECT_NEAR(ours.y(), xy[i].y, 1e-7) << i;
    // and back to the same pixel
    EXPECT_LT((kK.project_normalised(ours) - Eigen::Vector2d(px[i].x, px[i].y)).norm(), 1e-6);
  }
}

TEST(PinholeDistortion, IgnoringTheDistortionWouldMoveACornerPixelByPixels) {
  // What the distortion is worth at the image corner of this lens: the model must not drop it.
  PinholeIntrinsics rectified = kK;
  rectified.distortion = {};
  const Eigen::Vector2d corner(5, 5);
  EXPECT_GT((kK.normalise_pixel(corner) - rectified.normalise_pixel(corner)).norm() * kK.fx, 3.0);
}

TEST(PinholeCameraModel, AnySixDofPoseRoundTripsPixelToWorldToPixel) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  int tried = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Isometry3d X_WC = random_pose(rng);
    const PinholeCameraModel cam(kK, X_WC, -0.015);
    const Eigen::Vector2d uv(640 * U(rng), 480 * U(rng));
    // With depth: always a point; it maps back to the pixel.
    const auto p = cam.pixel_to_world(uv, 0.3 + U(rng));
    ASSERT_TRUE(p);
    const auto back = cam.world_to_pixel(*p);
    ASSERT_TRUE(back);
    EXPECT_LT((*back - uv).norm(), 1e-6);
    // Through the grasp plane, where the ray meets it.
    if (const auto q = cam.pixel_to_world(uv)) {
      ++tried;
      EXPECT_NEAR(q->z(), -0.015, 1e-9);
      EXPECT_LT((*cam.world_to_pixel(*q) - uv).norm(), 1e-6);
    }
  }
  EXPECT_GT(tried, 50);
}

TEST(PinholeCameraModel, RollAboutTheOpticalAxisTurnsTheImageNotTheCentrePoint) {
  // A camera straight down, then rolled 90 deg about its axis: the centre pixel sees the same
  // point, and the image's u axis now runs along -y_W instead of +x_W.
  const Eigen::Vector3d c(0.5, 0.1, 0.0);
  PinholeIntrinsics K{1000, 1000, 319.5, 239.5, 640, 480, {}};
  const Eigen::Isometry3d X0 = look_at(c + Eigen::Vector3d(0, 0, 0.5), c);
  Eigen::Isometry3d X90 = X0;
  X90.linear() =
      X0.linear() * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const PinholeCameraModel a(K, X0, 0.0), b(K, X90, 0.0);
  EXPECT_LT((*a.pixel_to_world({319.5, 239.5}) - c).norm(), 1e-12);
  EXPECT_LT((*b.pixel_to_world({319.5, 239.5}) - c).norm(), 1e-12);
  const Eigen::Vector3d du_a = *a.pixel_to_world({419.5, 239.5}) - c,
                        du_b = *b.pixel_to_world({419.5, 239.5}) - c;
  EXPECT_LT((du_a.normalized() - Eigen::Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((du_b.normalized() + Eigen::Vector3d::UnitY()).norm(), 1e-9);
}

TEST(ScaleShiftCameraModel, ScaledToHalfSizeMapsCorrespondingPixelsToTheSamePoint) {
  const auto full = ScaleShiftCameraModel::paper_full_frame();
  const auto half = full.resized(640, 360);
  EXPECT_DOUBLE_EQ(half.px_per_m(), 1100.0);
  EXPECT_EQ(half.centre_px(), Eigen::Vector2d(320, 180));
  for (const Eigen::Vector2d uv : {Eigen::Vector2d(100, 50), Eigen::Vector2d(1200, 700)})
    EXPECT_LT((*half.pixel_to_world(uv / 2) - *full.pixel_to_world(uv)).norm(), 1e-12);
}

TEST(ScaleShiftCameraModel, ScaledTo640x480KeepsTheVerticalFieldAndTheCentre) {
  const auto full = ScaleShiftCameraModel::paper_full_frame();
  const auto vga = full.resized(640, 480);
  EXPECT_NEAR(vga.px_per_m(), 2200.0 * 480 / 720, 1e-9);
  EXPECT_EQ(vga.centre_px(), Eigen::Vector2d(320, 240));
  EXPECT_LT((*vga.pixel_to_world({320, 240}) - full.p_W_centre()).norm(), 1e-12);
  // The image's top edge is the same table line as the full frame's.
  EXPECT_NEAR(vga.pixel_to_world({320, 0})->y(), full.pixel_to_world({640, 0})->y(), 1e-12);
  EXPECT_THROW(full.resized(0, 480), ConfigError);
}

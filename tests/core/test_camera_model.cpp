#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/camera_model.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/grasp.hpp"

using namespace clearbag;

namespace {
// A pinhole camera straight above c, u along +x_W, at a height that gives the paper's 22 px/cm
// on the grasp plane: it must agree exactly with the scale-and-shift mapping.
PinholeCameraModel overhead_camera_matching_paper() {
  const Eigen::Vector3d c(0.545, 0.086, -0.015);
  const double height = 0.45, f = 2200.0 * height;
  PinholeIntrinsics K{f, f, 640.0, 360.0, 1280, 720};
  return PinholeCameraModel(K, look_at(c + Eigen::Vector3d(0, 0, height), c), c.z());
}
}  // namespace

TEST(ScaleShiftCameraModel, PaperCentreMapsToC) {
  const auto cam = ScaleShiftCameraModel::paper_full_frame();
  const auto p = cam.pixel_to_world({640, 360});
  ASSERT_TRUE(p);
  EXPECT_NEAR((*p - Eigen::Vector3d(0.545, 0.086, -0.015)).norm(), 0.0, 1e-12);
}

TEST(ScaleShiftCameraModel, ImageAxesRunAlongBasePlusXAndMinusY) {
  const auto cam = ScaleShiftCameraModel::paper_full_frame();
  const Eigen::Vector3d p0 = *cam.pixel_to_world({640, 360});
  const Eigen::Vector3d pu = *cam.pixel_to_world({640 + 22, 360});  // 1 cm to the right
  const Eigen::Vector3d pv = *cam.pixel_to_world({640, 360 + 22});  // 1 cm down the image
  EXPECT_NEAR(pu.x() - p0.x(), 0.01, 1e-12);
  EXPECT_NEAR(pv.y() - p0.y(), -0.01, 1e-12);
}

TEST(ScaleShiftCameraModel, DataFrameAgreesWithFullFrameThroughTheCrop) {
  // A 64x36 data pixel x is full-frame pixel 320 + 10 x (the centre quarter resized by 1/10).
  const auto full = ScaleShiftCameraModel::paper_full_frame();
  const auto data = ScaleShiftCameraModel::paper_data_frame();
  for (double x : {0.0, 13.0, 32.0, 63.0})
    for (double y : {0.0, 18.0, 35.0}) {
      const auto a = *data.pixel_to_world({x, y});
      const auto b = *full.pixel_to_world({320 + 10 * x, 180 + 10 * y});
      EXPECT_NEAR((a - b).norm(), 0.0, 1e-12) << x << "," << y;
    }
}

TEST(ScaleShiftCameraModel, RejectsNonPositiveScale) {
  EXPECT_THROW(ScaleShiftCameraModel(0.0, {0, 0}, {0, 0, 0}, 10, 10), ConfigError);
  EXPECT_THROW(ScaleShiftCameraModel(std::nan(""), {0, 0}, {0, 0, 0}, 10, 10), ConfigError);
}

TEST(PinholeCameraModel, OverheadCameraAgreesWithScaleShiftOnRandomPoints) {
  const auto flat = ScaleShiftCameraModel::paper_full_frame();
  const auto pin = overhead_camera_matching_paper();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1280), V(0, 720);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d uv(U(rng), V(rng));
    const auto a = flat.pixel_to_world(uv);
    const auto b = pin.pixel_to_world(uv);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR((*a - *b).norm(), 0.0, 1e-9) << uv.transpose();
    const auto back = pin.world_to_pixel(*b);
    ASSERT_TRUE(back);
    EXPECT_NEAR((*back - uv).norm(), 0.0, 1e-6);
  }
}

TEST(PinholeCameraModel, DepthAlongOpticalAxisReconstructsThePoint) {
  const auto pin = overhead_camera_matching_paper();
  const Eigen::Vector3d p_W(0.6, 0.05, 0.02);  // 3.5 cm above the grasp plane
  const auto uv = pin.world_to_pixel(p_W);
  ASSERT_TRUE(uv);
  const auto back = pin.pixel_to_world(*uv, pin.depth_of(p_W));
  ASSERT_TRUE(back);
  EXPECT_NEAR((*back - p_W).norm(), 0.0, 1e-9);
}

TEST(PinholeCameraModel, TiltedCameraRoundTripsThroughThePlane) {
  const Eigen::Vector3d c(0.545, 0.086, -0.015);
  // 30 degrees from vertical, 0.45 m from the table point, looking along +y from behind (image top
  // is far): the real camera's geometry (rendering_notes.md).
  const double tilt = deg_to_rad(30.0), dist = 0.45;
  const Eigen::Vector3d eye = c + dist * Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt));
  PinholeIntrinsics K{940, 940, 640, 360, 1280, 720};
  PinholeCameraModel cam(K, look_at(eye, c), c.z());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1280), V(0, 720);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d uv(U(rng), V(rng));
    const auto p = cam.pixel_to_world(uv);
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->z(), c.z(), 1e-9);
    EXPECT_NEAR((*cam.world_to_pixel(*p) - uv).norm(), 0.0, 1e-6);
  }
}

TEST(CameraModel, PixelToPlaneMeetsAnyHeightOnTheRayOfTheTiltedPinhole) {
  const Eigen::Vector3d c(0.545, 0.086, -0.015);
  const double tilt = deg_to_rad(30.0), dist = 0.45;
  const Eigen::Vector3d eye = c + dist * Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt));
  PinholeCameraModel cam(PinholeIntrinsics{940, 940, 640, 360, 1280, 720}, look_at(eye, c), c.z());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1280), V(0, 720), Z(-0.05, 0.1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d uv(U(rng), V(rng));
    const double z = Z(rng);
    const auto p = cam.pixel_to_plane(uv, z);
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->z(), z, 1e-9);
    EXPECT_NEAR((*cam.world_to_pixel(*p) - uv).norm(), 0.0, 1e-6);  // on the pixel's ray
  }
  // At the grasp plane it is the depth-less mapping (a second path through the model).
  const Eigen::Vector2d uv(300, 200);
  EXPECT_NEAR((*cam.pixel_to_plane(uv, c.z()) - *cam.pixel_to_world(uv)).norm(), 0.0, 1e-9);
  // A plane above the camera lies behind it; NaN is no plane.
  EXPECT_FALSE(cam.pixel_to_plane(uv, eye.z() + 0.1));
  EXPECT_FALSE(cam.pixel_to_plane(uv, std::nan("")));
}

TEST(CameraModel, PixelToPlaneOfTheFlatModelIsItsGraspPlanePoint) {
  const auto flat = ScaleShiftCameraModel::paper_full_frame();
  const Eigen::Vector2d uv(900, 100);
  EXPECT_NEAR((*flat.pixel_to_plane(uv, 0.3) - *flat.pixel_to_world(uv)).norm(), 0.0, 1e-12);
}

TEST(PinholeIntrinsics, CropThenResizeMatchesThePaperDataFrame) {
  // The centre quarter of 1280x720 resized to 64x36: pixel centres follow OpenCV's convention.
  PinholeIntrinsics K{900, 900, 640, 360, 1280, 720};
  const auto Kd = K.cropped(320, 180, 640, 360).resized(64, 36);
  EXPECT_NEAR(Kd.fx, 90.0, 1e-12);
  EXPECT_NEAR(Kd.cx, (320 + 0.5) * 0.1 - 0.5, 1e-12);
  EXPECT_EQ(Kd.width, 64);
  PinholeIntrinsics bad{0, 900, 0, 0, 10, 10};
  EXPECT_THROW(bad.validate(), InputError);
}

// The angle mapping follows from the axis mapping: image direction (cos t, -sin t) in (u, v) goes
// to (cos t, sin t) in W, so the yaw equals the on-screen counter-clockwise image angle.
TEST(CameraModel, ScaleShiftYawEqualsImageAngle) {
  const auto cam = ScaleShiftCameraModel::paper_full_frame();
  for (double deg : {0.0, 10.0, 45.0, 90.0, 135.0, 170.0, 179.0}) {
    const double t = deg_to_rad(deg);
    EXPECT_NEAR(undirected_angle_distance(cam.image_angle_to_yaw({500, 300}, t), t), 0.0, 1e-9)
        << deg;
    EXPECT_NEAR(undirected_angle_distance(cam.yaw_to_image_angle({0.5, 0.1, -0.015}, t), t), 0.0,
                1e-9);
  }
}

TEST(CameraModel, TiltedPinholeAngleRoundTrip) {
  const Eigen::Vector3d c(0.545, 0.086, -0.015);
  const Eigen::Vector3d eye = c + 0.45 * Eigen::Vector3d(0, -0.5, std::sqrt(0.75));
  PinholeCameraModel cam({940, 940, 640, 360, 1280, 720}, look_at(eye, c), c.z());
  for (double deg = 0; deg < 180; deg += 7.5) {
    const double t = deg_to_rad(deg);
    const Eigen::Vector2d uv(800, 250);
    const double yaw = cam.image_angle_to_yaw(uv, t);
    const double back = cam.yaw_to_image_angle(*cam.pixel_to_world(uv), yaw);
    EXPECT_NEAR(undirected_angle_distance(back, t), 0.0, 1e-6) << deg;
  }
}

TEST(Angles, UndirectedDistanceIsModuloHalfTurn) {
  EXPECT_NEAR(rad_to_deg(undirected_angle_distance(deg_to_rad(179), deg_to_rad(1))), 2.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(undirected_angle_distance(deg_to_rad(170), deg_to_rad(10))), 20.0, 1e-9);
  EXPECT_NEAR(undirected_angle_distance(0.3, 0.3 + kPi), 0.0, 1e-12);
  EXPECT_NEAR(wrap_half_turn(-0.1), kPi - 0.1, 1e-12);
  EXPECT_GE(wrap_half_turn(-1e-18), 0.0);
  EXPECT_LT(wrap_half_turn(-1e-18), kPi);
}

TEST(GraspFrame, PointsDownWithXAlongTheGraspLine) {
  const double t = 0.7;
  const Eigen::Matrix3d R = R_WG_from_yaw(t);
  EXPECT_NEAR((R.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((R.col(0) - Eigen::Vector3d(std::cos(t), std::sin(t), 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  // The paper's R_c = diag(-1, 1, -1) is our theta = pi: the same grasp as theta = 0.
  EXPECT_NEAR((R_WG_from_yaw(kPi) - Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix()).norm(),
              0, 1e-12);
}

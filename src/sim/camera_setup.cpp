#include "clearbag/sim/camera_setup.hpp"

#include <cmath>

namespace clearbag::sim {

Eigen::Isometry3d camera_pose_X_WC(const CameraParams& p) {
  const Eigen::Vector3d p_W_eye =
      p.p_W_target +
      p.distance_m * Eigen::Vector3d(0.0, -std::sin(p.tilt_rad), std::cos(p.tilt_rad));
  return look_at(p_W_eye, p.p_W_target, Eigen::Vector3d::UnitX());
}

PinholeIntrinsics camera_intrinsics(const CameraParams& p) {
  PinholeIntrinsics K;
  K.fx = K.fy = p.px_per_m_at_target * p.distance_m;
  K.cx = 0.5 * (p.width_px - 1);
  K.cy = 0.5 * (p.height_px - 1);
  K.width = p.width_px;
  K.height = p.height_px;
  return K;
}

double camera_fovy_deg(const CameraParams& p) {
  const double f = p.px_per_m_at_target * p.distance_m;
  return 2.0 * std::atan(0.5 * p.height_px / f) * 180.0 / M_PI;
}

PinholeCameraModel make_camera_model(const CameraParams& p, double grasp_z_m) {
  return PinholeCameraModel(camera_intrinsics(p), camera_pose_X_WC(p), grasp_z_m);
}

}  // namespace clearbag::sim

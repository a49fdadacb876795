#pragma once
/// The simulated RGB-D camera's geometry: pose X_WC and pinhole intrinsics from CameraParams.

#include <Eigen/Geometry>

#include "clearbag/core/camera_model.hpp"
#include "clearbag/sim/sim_config.hpp"

namespace clearbag::sim {

/// Pose of the camera frame C (OpenCV: x right, y down, z forward) in W: at distance_m from the
/// target, its axis tilt_rad from vertical leaning toward +y_W, image u along +x_W.
Eigen::Isometry3d camera_pose_X_WC(const CameraParams& p);

/// Intrinsics: f = px_per_m_at_target x distance_m, principal point at the image centre
/// ((W - 1) / 2, (H - 1) / 2), which is where MuJoCo's projection puts the optical axis.
PinholeIntrinsics camera_intrinsics(const CameraParams& p);

/// MuJoCo's vertical field of view for these intrinsics [deg].
double camera_fovy_deg(const CameraParams& p);

/// The model planners get: pinhole at X_WC, pixels without depth meet the plane z_W = grasp_z_m.
PinholeCameraModel make_camera_model(const CameraParams& p, double grasp_z_m);

}  // namespace clearbag::sim

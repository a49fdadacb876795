#pragma once
/// The camera pose file: X_WC as `clearbag calibrate hand-eye` writes it and the ROS vision node
/// (camera_model/pose_source: file) and the CLI read it (docs/calibration.md).
///
///   {"base_frame": "base", "camera_frame": "camera_color_optical_frame",
///    "p_WC_m": [x, y, z], "quaternion_WC_wxyz": [w, x, y, z], "rpy_WC_rad": [r, p, y],
///    "calibration": {...}}
///
/// The quaternion is what is read; rpy_WC_rad (URDF's fixed-axis roll-pitch-yaw) is written beside
/// it for people and for a static_transform_publisher; "calibration" holds the residuals.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

namespace clearbag::calib {

struct CameraPose {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::string base_frame = "base";
  std::string camera_frame = "camera_color_optical_frame";
};

/// Throws InputError naming the file and the field when it cannot be read or is not a pose.
CameraPose read_camera_pose_file(const std::string& path);
/// Writes the pose and `calibration` (any JSON object; null for none). Throws InputError when the
/// file cannot be written.
void write_camera_pose_file(const std::string& path, const CameraPose& pose,
                            const nlohmann::json& calibration = nullptr);

/// Fixed-axis roll, pitch, yaw (URDF rpy: R = Rz(y) Ry(p) Rx(r)) [rad] and back.
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad);
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

/// The pose as JSON (the file's pose fields) and back (InputError naming `what`).
nlohmann::json camera_pose_to_json(const CameraPose& pose);
CameraPose camera_pose_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace clearbag::calib

#include "clearbag/calib/camera_pose_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::calib {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p; at p = +-pi/2 the roll is folded into the yaw.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

nlohmann::json camera_pose_to_json(const CameraPose& pose) {
  const Eigen::Vector3d p = pose.X_WC.translation();
  const Eigen::Quaterniond q(pose.X_WC.linear());
  const Eigen::Vector3d rpy = rpy_from_rotation(pose.X_WC.linear());
  return {{"base_frame", pose.base_frame},
          {"camera_frame", pose.camera_frame},
          {"p_WC_m", {p.x(), p.y(), p.z()}},
          {"quaternion_WC_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"rpy_WC_rad", {rpy.x(), rpy.y(), rpy.z()}}};
}

CameraPose camera_pose_from_json(const nlohmann::json& j, const std::string& what) {
  auto numbers = [&](const char* key, std::size_t n) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != n)
      throw InputError(what + ": '" + key + "' must be a list of " + std::to_string(n) +
                       " numbers");
    std::vector<double> v;
    for (const auto& x : j[key]) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw InputError(what + ": '" + key + "' must hold finite numbers");
      v.push_back(x.get<double>());
    }
    return v;
  };
  CameraPose pose;
  if (j.contains("base_frame") && j["base_frame"].is_string()) pose.base_frame = j["base_frame"];
  if (j.contains("camera_frame") && j["camera_frame"].is_string())
    pose.camera_frame = j["camera_frame"];
  const auto p = numbers("p_WC_m", 3);
  const auto q = numbers("quaternion_WC_wxyz", 4);
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (std::abs(quat.norm() - 1.0) > 1e-3)
    throw InputError(what + ": 'quaternion_WC_wxyz' is not a unit quaternion (norm " +
                     std::to_string(quat.norm()) + ")");
  pose.X_WC.linear() = quat.normalized().toRotationMatrix();
  pose.X_WC.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return pose;
}

CameraPose read_camera_pose_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("camera pose file " + path + ": cannot be opened");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("camera pose file " + path + ": not JSON (" + e.what() + ")");
  }
  return camera_pose_from_json(j, "camera pose file " + path);
}

void write_camera_pose_file(const std::string& path, const CameraPose& pose,
                            const nlohmann::json& calibration) {
  nlohmann::json j = camera_pose_to_json(pose);
  if (!calibration.is_null()) j["calibration"] = calibration;
  std::ofstream out(path);
  if (!out) throw InputError("camera pose file " + path + ": cannot be written");
  out << j.dump(2) << "\n";
  if (!out) throw InputError("camera pose file " + path + ": write failed");
}

}  // namespace clearbag::calib

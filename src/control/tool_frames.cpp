#include "clearbag/control/tool_frames.hpp"

#include "clearbag/control/so3.hpp"
#include "clearbag/core/angles.hpp"

namespace clearbag::control {

Eigen::Matrix3d top_down_rotation_closest_to(double theta_rad, const Eigen::Matrix3d& R_WE_now) {
  const Eigen::Matrix3d a = R_WG_from_yaw(theta_rad), b = R_WG_from_yaw(theta_rad + kPi);
  return rotation_angle_between(R_WE_now, a) <= rotation_angle_between(R_WE_now, b) ? a : b;
}

Eigen::Isometry3d tool_pose_for_grasp(const GraspPose& grasp, const Eigen::Matrix3d& R_WE_now) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = grasp.p_WG;
  X.linear() = top_down_rotation_closest_to(grasp.theta_rad, R_WE_now);
  return X;
}

Eigen::Matrix3d paper_R_f(double theta_d_rad) {
  return Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal() *
         Eigen::AngleAxisd(theta_d_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace clearbag::control

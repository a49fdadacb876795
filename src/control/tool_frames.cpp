#include "clearbag/control/tool_frames.hpp"

#include <algorithm>
#include <cmath>

#include "clearbag/control/so3.hpp"
#include "clearbag/core/angles.hpp"

namespace clearbag::control {

Eigen::Matrix3d top_down_rotation_closest_to(double theta_rad, const Eigen::Matrix3d& R_WE_now) {
  const Eigen::Matrix3d a = R_WG_from_yaw(theta_rad), b = R_WG_from_yaw(theta_rad + kPi);
  return rotation_angle_between(R_WE_now, a) <= rotation_angle_between(R_WE_now, b) ? a : b;
}

Eigen::Matrix3d top_down_rotation_within_wrist_range(double theta_rad,
                                                     const Eigen::Matrix3d& R_WE_now,
                                                     double q_wrist_rad, double lower_rad,
                                                     double upper_rad, double min_margin_rad) {
  const Eigen::Matrix3d cand[2] = {R_WG_from_yaw(theta_rad), R_WG_from_yaw(theta_rad + kPi)};
  double angle[2], margin[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d w = so3_log(R_WE_now.transpose() * cand[k]);
    const double q = q_wrist_rad + w.z();  // body z of E is the j6 axis
    angle[k] = w.norm();
    margin[k] = std::min(q - lower_rad, upper_rad - q);
  }
  const bool ok0 = margin[0] >= min_margin_rad, ok1 = margin[1] >= min_margin_rad;
  if (ok0 && ok1) return angle[0] <= angle[1] ? cand[0] : cand[1];
  if (ok0 != ok1) return ok0 ? cand[0] : cand[1];
  return margin[0] >= margin[1] ? cand[0] : cand[1];
}

Eigen::Matrix3d top_down_rotation_for_carry(double theta_rad, double theta_carry_rad,
                                            const Eigen::Matrix3d& R_WE_now, double q_wrist_rad,
                                            double lower_rad, double upper_rad,
                                            double min_margin_rad) {
  const Eigen::Matrix3d cand[2] = {R_WG_from_yaw(theta_rad), R_WG_from_yaw(theta_rad + kPi)};
  double approach[2], carry[2];
  bool ok[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d w = so3_log(R_WE_now.transpose() * cand[k]);
    const double q = q_wrist_rad + w.z();  // body z of E is the j6 axis
    ok[k] = std::min(q - lower_rad, upper_rad - q) >= min_margin_rad;
    approach[k] = w.norm();
    const Eigen::Matrix3d R_carry = top_down_rotation_within_wrist_range(
        theta_carry_rad, cand[k], q, lower_rad, upper_rad, min_margin_rad);
    carry[k] = rotation_angle_between(cand[k], R_carry);
  }
  if (!ok[0] && !ok[1])
    return top_down_rotation_within_wrist_range(theta_rad, R_WE_now, q_wrist_rad, lower_rad, upper_rad,
                                                min_margin_rad);
  if (ok[0] != ok[1]) return ok[0] ? cand[0] : cand[1];
  if (std::abs(carry[0] - carry[1]) > 1e-9) return carry[0] < carry[1] ? cand[0] : cand[1];
  return approach[0] <= approach[1] ? cand[0] : cand[1];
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

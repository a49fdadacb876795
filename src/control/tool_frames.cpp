#include "clearbag/control/tool_frames.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "clearbag/control/so3.hpp"
#include "clearbag/core/angles.hpp"

namespace clearbag::control {

Eigen::Matrix3d top_down_rotation_closest_to(double theta_rad, const Eigen::Matrix3d& R_WE_now) {
  const Eigen::Matrix3d a = R_WG_from_yaw(theta_rad), b = R_WG_from_yaw(theta_rad + kPi);
  return rotation_angle_between(R_WE_now, a) <= rotation_angle_between(R_WE_now, b) ? a : b;
}

namespace {
// The grasp's two half turns from R_WE_now: each rotation, the turn to it [rad] and the room
// right_j6 keeps to its nearer limit after it [rad] (body z of E is the j6 axis, so the turn
// moves j6 by about the z component of its log).
struct HalfTurn {
  Eigen::Matrix3d R;
  double turn_rad, q_wrist_rad, margin_rad;
};
std::array<HalfTurn, 2> half_turns(double theta_rad, const Eigen::Matrix3d& R_WE_now,
                                   double q_wrist_rad, double lower_rad, double upper_rad) {
  std::array<HalfTurn, 2> c;
  for (int k = 0; k < 2; ++k) {
    c[k].R = R_WG_from_yaw(theta_rad + k * kPi);
    const Eigen::Vector3d w = so3_log(R_WE_now.transpose() * c[k].R);
    c[k].turn_rad = w.norm();
    c[k].q_wrist_rad = q_wrist_rad + w.z();
    c[k].margin_rad = std::min(c[k].q_wrist_rad - lower_rad, upper_rad - c[k].q_wrist_rad);
  }
  return c;
}
}  // namespace

Eigen::Matrix3d top_down_rotation_within_wrist_range(double theta_rad,
                                                     const Eigen::Matrix3d& R_WE_now,
                                                     double q_wrist_rad, double lower_rad,
                                                     double upper_rad, double min_margin_rad) {
  const auto c = half_turns(theta_rad, R_WE_now, q_wrist_rad, lower_rad, upper_rad);
  const bool ok0 = c[0].margin_rad >= min_margin_rad, ok1 = c[1].margin_rad >= min_margin_rad;
  if (ok0 && ok1) return c[0].turn_rad <= c[1].turn_rad ? c[0].R : c[1].R;
  if (ok0 != ok1) return ok0 ? c[0].R : c[1].R;
  return c[0].margin_rad >= c[1].margin_rad ? c[0].R : c[1].R;
}

Eigen::Matrix3d top_down_rotation_for_carry(double theta_rad, double theta_carry_rad,
                                            const Eigen::Matrix3d& R_WE_now, double q_wrist_rad,
                                            double lower_rad, double upper_rad,
                                            double min_margin_rad) {
  const auto c = half_turns(theta_rad, R_WE_now, q_wrist_rad, lower_rad, upper_rad);
  const bool ok0 = c[0].margin_rad >= min_margin_rad, ok1 = c[1].margin_rad >= min_margin_rad;
  if (!ok0 && !ok1)
    return top_down_rotation_within_wrist_range(theta_rad, R_WE_now, q_wrist_rad, lower_rad,
                                                upper_rad, min_margin_rad);
  if (ok0 != ok1) return ok0 ? c[0].R : c[1].R;
  double carry[2];
  for (int k = 0; k < 2; ++k)
    carry[k] = rotation_angle_between(
        c[k].R, top_down_rotation_within_wrist_range(theta_carry_rad, c[k].R, c[k].q_wrist_rad,
                                                     lower_rad, upper_rad, min_margin_rad));
  if (std::abs(carry[0] - carry[1]) > 1e-9) return carry[0] < carry[1] ? c[0].R : c[1].R;
  return c[0].turn_rad <= c[1].turn_rad ? c[0].R : c[1].R;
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

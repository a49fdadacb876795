#include "clearbag/control/trajectory.hpp"

#include <Eigen/LU>
#include <algorithm>

#include "clearbag/control/so3.hpp"

namespace clearbag::control {

Eigen::Vector4d cubic_coefficients_paper(double t_i, double t_f, double x_i, double x_f) {
  Eigen::Matrix4d A;
  A << 1, t_i, t_i * t_i, t_i * t_i * t_i,  //
      1, t_f, t_f * t_f, t_f * t_f * t_f,   //
      0, 1, 2 * t_i, 3 * t_i * t_i,         //
      0, 1, 2 * t_f, 3 * t_f * t_f;
  const Eigen::Vector4d q(x_i, x_f, 0.0, 0.0);
  return A.fullPivLu().solve(q);
}

Eigen::Vector3d cubic_blend(double tau) {
  if (!(tau > 0.0)) return {0.0, 0.0, 0.0};  // also NaN
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  return {tau * tau * (3.0 - 2.0 * tau), 6.0 * tau * (1.0 - tau), 6.0 - 12.0 * tau};
}

CubicPositionTrajectory::CubicPositionTrajectory(const Eigen::Vector3d& p_start,
                                                 const Eigen::Vector3d& p_goal, double t_start_s,
                                                 double duration_s)
    : p_start_(p_start),
      p_goal_(p_goal),
      t_start_s_(t_start_s),
      duration_s_(std::max(0.0, duration_s)) {}

PositionSample CubicPositionTrajectory::sample(double t_s) const {
  PositionSample out;
  if (duration_s_ <= 0.0) {
    out.p_W = t_s >= t_start_s_ ? p_goal_ : p_start_;
    return out;
  }
  const Eigen::Vector3d s = cubic_blend((t_s - t_start_s_) / duration_s_);
  const Eigen::Vector3d d = p_goal_ - p_start_;
  out.p_W = p_start_ + s[0] * d;
  out.v_W = (s[1] / duration_s_) * d;
  out.a_W = (s[2] / (duration_s_ * duration_s_)) * d;
  return out;
}

RotationTrajectory::RotationTrajectory(const Eigen::Matrix3d& R_start,
                                       const Eigen::Matrix3d& R_goal, double t_start_s,
                                       double duration_s)
    : R_start_(R_start),
      R_goal_(R_goal),
      w_final_(so3_log(R_start.transpose() * R_goal)),
      t_start_s_(t_start_s),
      duration_s_(std::max(0.0, duration_s)) {}

RotationSample RotationTrajectory::sample(double t_s) const {
  RotationSample out;
  if (duration_s_ <= 0.0) {
    out.R_W = t_s >= t_start_s_ ? R_goal_ : R_start_;
    out.w_body = t_s >= t_start_s_ ? w_final_ : Eigen::Vector3d::Zero();
    return out;
  }
  const Eigen::Vector3d s = cubic_blend((t_s - t_start_s_) / duration_s_);
  const Eigen::Vector3d w = s[0] * w_final_;
  const Eigen::Vector3d wdot = (s[1] / duration_s_) * w_final_;
  out.w_body = w;
  out.R_W = s[0] >= 1.0 ? R_goal_ : Eigen::Matrix3d(R_start_ * so3_exp(w));
  // General form (valid for any w(t)): omega_W = R_d J_r(w) wdot.
  out.w_W = out.R_W * (so3_right_jacobian(w) * wdot);
  return out;
}

PoseTrajectory::PoseTrajectory(const Eigen::Isometry3d& X_start, const Eigen::Isometry3d& X_goal,
                               double t_start_s, double duration_s)
    : position_(X_start.translation(), X_goal.translation(), t_start_s, duration_s),
      rotation_(X_start.linear(), X_goal.linear(), t_start_s, duration_s) {}

PoseSample PoseTrajectory::sample(double t_s) const {
  const PositionSample p = position_.sample(t_s);
  const RotationSample r = rotation_.sample(t_s);
  PoseSample out;
  out.p_WE = p.p_W;
  out.v_WE = p.v_W;
  out.R_WE = r.R_W;
  out.w_WE = r.w_W;
  return out;
}

}  // namespace clearbag::control

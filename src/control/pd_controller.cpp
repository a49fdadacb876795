#include "clearbag/control/pd_controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/control/so3.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

const char* to_string(ControlStatus s) {
  switch (s) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kSlowingNearSingularity:
      return "slowing_near_singularity";
    case ControlStatus::kSaturated:
      return "saturated";
    case ControlStatus::kJointLimit:
      return "joint_limit";
    case ControlStatus::kFloor:
      return "floor";
    case ControlStatus::kNanRejected:
      return "nan_rejected";
  }
  return "unknown";
}

namespace {
void require(bool ok, const std::string& field, const std::string& expected, double got) {
  if (!ok) {
    std::ostringstream m;
    m << "ControllerConfig." << field << ": expected " << expected << ", got " << got;
    throw ConfigError(m.str());
  }
}
}  // namespace

void ControllerConfig::validate() const {
  for (int i = 0; i < 6; ++i) {
    require(std::isfinite(kp[i]) && kp[i] > 0.0, "kp[" + std::to_string(i) + "]",
            "a finite value > 0", kp[i]);
    require(std::isfinite(kd[i]) && kd[i] >= 0.0, "kd[" + std::to_string(i) + "]",
            "a finite value >= 0", kd[i]);
  }
  require(derivative_window >= 1 && derivative_window <= 16, "derivative_window", "1..16",
          derivative_window);
  require(std::isfinite(period_s) && period_s > 0.0 && period_s <= 0.1, "period_s", "(0, 0.1] s",
          period_s);
  for (int i = 0; i < kArmDof; ++i)
    require(std::isfinite(velocity_limit_rad_s[i]) && velocity_limit_rad_s[i] > 0.0,
            "velocity_limit_rad_s[" + std::to_string(i) + "]", "a finite value > 0 rad/s",
            velocity_limit_rad_s[i]);
  require(std::isfinite(joint_limit_margin_rad) && joint_limit_margin_rad >= 0.0 &&
              joint_limit_margin_rad < 0.5,
          "joint_limit_margin_rad", "[0, 0.5) rad", joint_limit_margin_rad);
  require(std::isfinite(singular_value_threshold) && singular_value_threshold >= 0.0,
          "singular_value_threshold", "a finite value >= 0", singular_value_threshold);
  require(std::isfinite(max_damping) && max_damping >= 0.0, "max_damping", "a finite value >= 0",
          max_damping);
  require(singular_value_threshold > 0.0 || max_damping == 0.0, "singular_value_threshold",
          "> 0 when max_damping > 0", singular_value_threshold);
  require(std::isfinite(floor_z_m), "floor_z_m", "a finite height in m", floor_z_m);
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_d) {
  return 0.5 *
         (R_d.col(0).cross(R.col(0)) + R_d.col(1).cross(R.col(1)) + R_d.col(2).cross(R.col(2)));
}

double damped_pseudo_inverse_solve(const Jacobian67& J, const Vector6d& V, double threshold,
                                   double max_damping, JointVector& qdot, double& sigma_min) {
  Eigen::Matrix<double, 6, 6> M = J * J.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(M, Eigen::EigenvaluesOnly);
  sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  double lambda = 0.0;
  if (sigma_min < threshold) {
    const double r = sigma_min / threshold;
    lambda = max_damping * std::sqrt(std::max(0.0, 1.0 - r * r));
  }
  M.diagonal().array() += lambda * lambda;
  qdot.noalias() = J.transpose() * M.llt().solve(V);
  return lambda;
}

PdController::PdController(const ArmModel& model, const ControllerConfig& config)
    : model_(model), config_(config), ws_(model_) {
  config_.validate();
  limit_ = config_.velocity_limit_rad_s.cwiseMin(model_.velocity_limit_rad_s);
  reset();
}

bool PdController::set_period_s(double period_s) noexcept {
  if (!(std::isfinite(period_s) && period_s > 0.0 && period_s <= 0.1)) return false;
  config_.period_s = period_s;
  return true;
}

void PdController::reset() {
  hist_count_ = 0;
  hist_head_ = 0;
}

ControlOutput PdController::update(const JointVector& q, double t_s, const PoseSample& d) noexcept {
  ControlOutput out;
  const auto reject = [&out] {
    out.qdot_rad_s.setZero();
    out.flags |= status_bit(ControlStatus::kNanRejected);
    out.status = ControlStatus::kNanRejected;
    return out;
  };
  if (!q.allFinite() || !std::isfinite(t_s) || !d.p_WE.allFinite() || !d.R_WE.allFinite() ||
      !d.v_WE.allFinite() || !d.w_WE.allFinite())
    return reject();

  forward_kinematics(model_, q, ws_);
  jacobian_WE(model_, ws_, J_);
  out.X_WE = ws_.X_WE;
  const Eigen::Vector3d p = ws_.X_WE.translation();
  const Eigen::Matrix3d R = ws_.X_WE.linear();

  // error, current minus desired
  Vector6d e;
  e << p - d.p_WE, orientation_error(R, d.R_WE);
  out.error = e;
  out.position_error_m = e.head<3>().norm();
  out.angle_error_rad = so3_log(d.R_WE.transpose() * R).norm();

  // edot: mean of the last N differences = (e_k - e_{k-N}) / (t_k - t_{k-N})
  hist_head_ = (hist_head_ + 1) % kHistory;
  e_hist_[hist_head_] = e;
  t_hist_[hist_head_] = t_s;
  hist_count_ = std::min(hist_count_ + 1, kHistory);
  const int n = std::min(hist_count_ - 1, config_.derivative_window);
  Vector6d edot = Vector6d::Zero();
  if (n > 0) {
    const int old = (hist_head_ - n + kHistory) % kHistory;
    const double dt = t_s - t_hist_[old];
    if (dt > 1e-9) edot = (e - e_hist_[old]) / dt;
  }
  out.error_rate = edot;

  Vector6d V = -config_.kp.cwiseProduct(e) - config_.kd.cwiseProduct(edot);
  if (config_.use_feedforward) {
    V.head<3>() += d.v_WE;
    if (config_.angular_feedforward) V.tail<3>() += d.w_WE;
  }

  // floor, on the commanded twist
  const double h = config_.period_s;
  const double floor_z = config_.floor_z_m;
  const double vz_min = p.z() >= floor_z ? (floor_z - p.z()) / h : 0.0;
  if (V[2] < vz_min) {
    V[2] = vz_min;
    out.flags |= status_bit(ControlStatus::kFloor);
  }

  // damped least squares
  JointVector qdot;
  const double lambda = damped_pseudo_inverse_solve(J_, V, config_.singular_value_threshold,
                                                    config_.max_damping, qdot, out.sigma_min);
  if (lambda > 0.0) out.flags |= status_bit(ControlStatus::kSlowingNearSingularity);

  // joint position limits: stop at (limit - margin) within one period
  for (int i = 0; i < kArmDof; ++i) {
    const double hi = model_.upper_rad[i] - config_.joint_limit_margin_rad;
    const double lo = model_.lower_rad[i] + config_.joint_limit_margin_rad;
    if (qdot[i] > 0.0 && q[i] + qdot[i] * h > hi) {
      qdot[i] = std::max(0.0, (hi - q[i]) / h);
      out.flags |= status_bit(ControlStatus::kJointLimit);
    } else if (qdot[i] < 0.0 && q[i] + qdot[i] * h < lo) {
      qdot[i] = std::min(0.0, (lo - q[i]) / h);
      out.flags |= status_bit(ControlStatus::kJointLimit);
    }
  }

  // saturation, keeping the direction
  const double ratio = (qdot.cwiseAbs().array() / limit_.array()).maxCoeff();
  if (ratio > 1.0) {
    qdot /= ratio;
    out.flags |= status_bit(ControlStatus::kSaturated);
  }

  // final floor check on what is actually commanded
  const double vz = J_.row(2).dot(qdot);
  if (vz < 0.0 && p.z() + vz * h < floor_z) {
    const double scale = p.z() > floor_z ? std::clamp((floor_z - p.z()) / (vz * h), 0.0, 1.0) : 0.0;
    qdot *= scale;
    out.flags |= status_bit(ControlStatus::kFloor);
  }

  if (!qdot.allFinite()) return reject();
  // belt and braces: the command is within the limits whatever happened above
  qdot = qdot.cwiseMax(-limit_).cwiseMin(limit_);
  out.qdot_rad_s = qdot;
  out.speed_ratio = (qdot.cwiseAbs().array() / limit_.array()).maxCoeff();
  out.status = ControlStatus::kOk;
  for (int s = kControlStatusCount - 1; s > 0; --s) {
    if (out.flags & (1u << s)) {
      out.status = static_cast<ControlStatus>(s);
      break;
    }
  }
  return out;
}

}  // namespace clearbag::control

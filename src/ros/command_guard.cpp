#include "clearbag/ros/command_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::ros {
namespace {
void require(bool ok, const std::string& field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream os;
  os << "CommandGuardConfig." << field << " = " << value << ": expected " << expected;
  throw ConfigError(os.str());
}
}  // namespace

void CommandGuardConfig::validate() const {
  require(std::isfinite(joint_state_timeout_s) && joint_state_timeout_s > 0,
          "joint_state_timeout_s", joint_state_timeout_s, "> 0 s");
  require(std::isfinite(command_timeout_s) && command_timeout_s > 0, "command_timeout_s",
          command_timeout_s, "> 0 s");
  require(std::isfinite(velocity_scale) && velocity_scale > 0 && velocity_scale <= 1,
          "velocity_scale", velocity_scale, "in (0, 1]");
  require(std::isfinite(position_margin_rad) && position_margin_rad >= 0, "position_margin_rad",
          position_margin_rad, ">= 0 rad");
  require(std::isfinite(limit_violation_tol_rad) && limit_violation_tol_rad >= 0,
          "limit_violation_tol_rad", limit_violation_tol_rad, ">= 0 rad");
  require(std::isfinite(stop_hold_s) && stop_hold_s >= 0, "stop_hold_s", stop_hold_s, ">= 0 s");
}

const char* to_string(GuardStatus s) {
  switch (s) {
    case GuardStatus::kOk:
      return "ok";
    case GuardStatus::kClamped:
      return "clamped";
    case GuardStatus::kNearLimit:
      return "near_limit";
    case GuardStatus::kNoCommand:
      return "no_command";
    case GuardStatus::kStoppedStaleJointState:
      return "stopped_stale_joint_state";
    case GuardStatus::kStoppedNonFinite:
      return "stopped_non_finite";
    case GuardStatus::kStoppedLimitViolation:
      return "stopped_limit_violation";
    case GuardStatus::kStoppedRequested:
      return "stopped_requested";
    case GuardStatus::kStoppedRobotState:
      return "stopped_robot_state";
  }
  return "unknown";
}

CommandGuard::CommandGuard(const CommandGuardConfig& config, const JointVector& lower_rad,
                           const JointVector& upper_rad, const JointVector& velocity_limit_rad_s)
    : config_(config), lower_(lower_rad), upper_(upper_rad) {
  config_.validate();
  for (int j = 0; j < kArmDof; ++j) {
    std::ostringstream os;
    os << "CommandGuard: joint " << j << " limits [" << lower_rad[j] << ", " << upper_rad[j]
       << "] rad, velocity " << velocity_limit_rad_s[j]
       << " rad/s: expected finite lower < upper and velocity > 0";
    if (!std::isfinite(lower_rad[j]) || !std::isfinite(upper_rad[j]) ||
        !(lower_rad[j] < upper_rad[j]) || !std::isfinite(velocity_limit_rad_s[j]) ||
        !(velocity_limit_rad_s[j] > 0))
      throw ConfigError(os.str());
  }
  vmax_ = config_.velocity_scale * velocity_limit_rad_s;
}

void CommandGuard::reset() {
  stopped_ = false;
  stop_reason_ = GuardStatus::kOk;
}

GuardOutput CommandGuard::stop(GuardStatus reason, double now_s) {
  if (!stopped_) {
    stopped_ = true;
    stop_reason_ = reason;
    stop_time_s_ = now_s;
  }
  GuardOutput out;
  out.status = stop_reason_;
  out.qdot_rad_s.setZero();
  out.publish = !(now_s - stop_time_s_ > config_.stop_hold_s);
  return out;
}

GuardOutput CommandGuard::step(const GuardInput& in) {
  if (stopped_) return stop(stop_reason_, in.now_s);
  if (in.robot_stopped) return stop(GuardStatus::kStoppedRobotState, in.now_s);
  if (in.stop_requested) return stop(GuardStatus::kStoppedRequested, in.now_s);
  // Joint state: present, fresh, finite, inside the limits.
  if (!in.state || !(in.now_s - in.state_received_s <= config_.joint_state_timeout_s))
    return stop(GuardStatus::kStoppedStaleJointState, in.now_s);
  const JointVector& q = in.state->q_rad;
  if (!q.allFinite()) return stop(GuardStatus::kStoppedNonFinite, in.now_s);
  for (int j = 0; j < kArmDof; ++j)
    if (q[j] < lower_[j] - config_.limit_violation_tol_rad ||
        q[j] > upper_[j] + config_.limit_violation_tol_rad)
      return stop(GuardStatus::kStoppedLimitViolation, in.now_s);

  GuardOutput out;
  if (!in.qdot_rad_s || !(in.now_s - in.command_received_s <= config_.command_timeout_s)) {
    out.status = GuardStatus::kNoCommand;
    return out;  // zero velocity, keep publishing so the robot holds
  }
  JointVector qdot = *in.qdot_rad_s;
  if (!qdot.allFinite()) return stop(GuardStatus::kStoppedNonFinite, in.now_s);
  out.status = GuardStatus::kOk;
  // Scale the whole vector (keeps the direction of a Cartesian motion) to the velocity limits.
  double scale = 1.0;
  for (int j = 0; j < kArmDof; ++j)
    if (std::abs(qdot[j]) > vmax_[j]) scale = std::min(scale, vmax_[j] / std::abs(qdot[j]));
  if (scale < 1.0) {
    qdot *= scale;
    out.status = GuardStatus::kClamped;
  }
  // Never drive further into a near position limit.
  for (int j = 0; j < kArmDof; ++j) {
    const bool near_low = q[j] <= lower_[j] + config_.position_margin_rad && qdot[j] < 0;
    const bool near_high = q[j] >= upper_[j] - config_.position_margin_rad && qdot[j] > 0;
    if (near_low || near_high) {
      qdot[j] = 0.0;
      out.status = GuardStatus::kNearLimit;
    }
  }
  // Belt and braces against rounding in the scaling.
  for (int j = 0; j < kArmDof; ++j) qdot[j] = std::clamp(qdot[j], -vmax_[j], vmax_[j]);
  out.qdot_rad_s = qdot;
  return out;
}

}  // namespace clearbag::ros

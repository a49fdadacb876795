#include "clearbag/ros/hover_behaviour.hpp"

#include <cmath>
#include <cstdio>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::ros {

void HoverConfig::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!p_W_table.allFinite()) throw ConfigError("hover/p_W_table: expected 3 finite numbers [m]");
  if (!positive(height_m)) throw ConfigError("hover/height_m: expected > 0 m");
  if (!positive(max_linear_speed_m_s))
    throw ConfigError("hover/max_linear_speed_m_s: expected > 0 m/s");
  if (!positive(max_angular_speed_rad_s))
    throw ConfigError("hover/max_angular_speed_rad_s: expected > 0 rad/s");
  if (!(std::isfinite(settle_s) && settle_s >= 0))
    throw ConfigError("hover/settle_s: expected >= 0 s");
}

const char* to_string(HoverPhase phase) {
  switch (phase) {
    case HoverPhase::kMoving:
      return "moving";
    case HoverPhase::kReached:
      return "reached";
    case HoverPhase::kRefused:
      return "refused";
    case HoverPhase::kFailed:
      return "failed";
  }
  return "";
}

HoverBehaviour::HoverBehaviour(const control::ArmModel& model, const control::RobotCell& cell,
                               const HoverConfig& config, double velocity_scale)
    : model_(model), cell_(cell), config_(config) {
  config_.validate();
  options_.velocity_scale = velocity_scale;
  options_.max_linear_speed_m_s = config_.max_linear_speed_m_s;
  options_.max_angular_speed_rad_s = config_.max_angular_speed_rad_s;
  options_.settle_s = config_.settle_s;
  options_.controller.floor_z_m = cell_.floor_z_m;
  options_.validate();
}

Eigen::Vector3d HoverBehaviour::p_WE_target() const {
  return config_.p_W_table + Eigen::Vector3d(0.0, 0.0, config_.height_m);
}

namespace {
std::string mm(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f, %.1f) mm", 1e3 * p.x(), 1e3 * p.y(), 1e3 * p.z());
  return buf;
}
}  // namespace

JointVector HoverBehaviour::step(const JointState& state, const std::vector<ProposalSet>&,
                                 double dt_s, Robot&) {
  if (finished()) return JointVector::Zero();
  if (!move_) {  // before the first command: the target, pointing down, from where the arm is
    const Eigen::Vector3d p = p_WE_target();
    if (!cell_.workspace.contains(p) || p.z() < cell_.floor_z_m) {
      phase_ = HoverPhase::kRefused;
      report_ = "the target " + mm(p) + " is outside the workspace box or below the floor";
      return JointVector::Zero();
    }
    Eigen::Isometry3d X_WE_goal = Eigen::Isometry3d::Identity();
    X_WE_goal.translation() = p;
    X_WE_goal.linear() = control::top_down_rotation_closest_to(
        0.0, control::tool_pose(model_, state.q_rad).linear());
    move_.emplace(model_, X_WE_goal, options_, dt_s);
  }
  const JointVector qdot = move_->step(state);
  if (move_->status() == calib::ToolMove::Status::kMoving) return qdot;
  if (move_->status() == calib::ToolMove::Status::kFailed) {
    phase_ = HoverPhase::kFailed;
    report_ = move_->result().failure + ": fingertips at " +
              mm(control::tool_pose(model_, state.q_rad).translation()) + ", target " +
              mm(p_WE_target());
    return JointVector::Zero();
  }
  phase_ = HoverPhase::kReached;
  const Eigen::Vector3d p_WE = control::tool_pose(model_, state.q_rad).translation();
  offset_ = p_WE - p_WE_target();
  char above[64];
  std::snprintf(above, sizeof above, "; the target is %.1f mm above the table point",
                1e3 * config_.height_m);
  report_ = "fingertips at " + mm(p_WE) + ", target " + mm(p_WE_target()) + ", offset " +
            mm(offset_) + above;
  return JointVector::Zero();
}

}  // namespace clearbag::ros

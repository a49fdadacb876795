#include "clearbag/calib/tool_moves.hpp"

#include <algorithm>
#include <cmath>

#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::calib {

void ToolMoveOptions::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!(positive(velocity_scale) && velocity_scale <= 1.0))
    throw ConfigError("ToolMoveOptions.velocity_scale must be in (0, 1]");
  if (!positive(max_linear_speed_m_s))
    throw ConfigError("ToolMoveOptions.max_linear_speed_m_s must be > 0 m/s");
  if (!positive(max_angular_speed_rad_s))
    throw ConfigError("ToolMoveOptions.max_angular_speed_rad_s must be > 0 rad/s");
  if (!positive(min_duration_s)) throw ConfigError("ToolMoveOptions.min_duration_s must be > 0 s");
  if (!(std::isfinite(settle_s) && settle_s >= 0))
    throw ConfigError("ToolMoveOptions.settle_s must be >= 0 s");
  if (!positive(position_tolerance_m) || !positive(angle_tolerance_rad))
    throw ConfigError("ToolMoveOptions: tolerances must be > 0");
  controller.validate();
}

namespace {
control::ControllerConfig scaled_controller(const control::ArmModel& model,
                                            const ToolMoveOptions& options, double period_s) {
  options.validate();
  control::ControllerConfig cc = options.controller;
  cc.period_s = period_s;
  cc.velocity_limit_rad_s =
      cc.velocity_limit_rad_s.cwiseMin(options.velocity_scale * model.velocity_limit_rad_s);
  return cc;
}
}  // namespace

ToolMove::ToolMove(const control::ArmModel& model, const Eigen::Isometry3d& X_WE_goal,
                   const ToolMoveOptions& options, double period_s)
    : model_(model),
      X_WE_goal_(X_WE_goal),
      options_(options),
      controller_(model, scaled_controller(model, options, period_s)) {}

void ToolMove::fail(const std::string& why) {
  if (status_ != Status::kMoving) return;
  status_ = Status::kFailed;
  result_.failure = why;
}

JointVector ToolMove::step(const JointState& s) {
  if (status_ != Status::kMoving) return JointVector::Zero();
  if (!trajectory_) {
    if (!X_WE_goal_.matrix().allFinite()) {
      fail("the goal is not finite");
      return JointVector::Zero();
    }
    const Eigen::Isometry3d X_WE_start = control::tool_pose(model_, s.q_rad);
    if (X_WE_goal_.translation().z() < options_.controller.floor_z_m) {
      fail("the goal is below the workspace floor");
      result_.X_WE_final = X_WE_start;
      return JointVector::Zero();
    }
    const double dist = (X_WE_goal_.translation() - X_WE_start.translation()).norm();
    const double angle = control::rotation_angle_between(X_WE_start.linear(), X_WE_goal_.linear());
    // The cubic's peak speed is 1.5 x the mean: the duration keeps that within the caps.
    result_.duration_s =
        std::max({options_.min_duration_s, 1.5 * dist / options_.max_linear_speed_m_s,
                  1.5 * angle / options_.max_angular_speed_rad_s});
    t0_s_ = s.stamp_s;
    trajectory_.emplace(X_WE_start, X_WE_goal_, t0_s_, result_.duration_s);
  }
  const control::ControlOutput out =
      controller_.update(s.q_rad, s.stamp_s, trajectory_->sample(s.stamp_s));
  ++result_.cycles;
  for (int i = 0; i < kArmDof; ++i)
    result_.max_joint_speed_ratio =
        std::max(result_.max_joint_speed_ratio,
                 std::abs(out.qdot_rad_s[i]) / model_.velocity_limit_rad_s[i]);
  result_.X_WE_final = out.X_WE;
  const double t = s.stamp_s - t0_s_;
  const bool close =
      (out.X_WE.translation() - X_WE_goal_.translation()).norm() < options_.position_tolerance_m &&
      control::rotation_angle_between(out.X_WE.linear(), X_WE_goal_.linear()) <
          options_.angle_tolerance_rad;
  if (t >= result_.duration_s && close) {
    status_ = Status::kReached;
    result_.reached = true;
    return JointVector::Zero();
  }
  if (t > result_.duration_s + options_.settle_s) {
    fail("the goal was not reached within the trajectory and settle time");
    return JointVector::Zero();
  }
  return out.qdot_rad_s;
}

ToolMoveResult move_tool_to(Robot& robot, const control::ArmModel& model,
                            const Eigen::Isometry3d& X_WE_goal, const ToolMoveOptions& options) {
  ToolMove move(model, X_WE_goal, options, robot.control_period_s());
  JointState s = robot.read_state();
  while (true) {
    const JointVector qdot = move.step(s);
    if (move.status() != ToolMove::Status::kMoving) break;
    robot.command_joint_velocity(qdot);
    if (!robot.wait_for_next_cycle()) {
      move.fail("the robot stopped taking commands");
      break;
    }
    s = robot.read_state();
  }
  ToolMoveResult res = move.result();
  if (res.cycles == 0) return res;  // refused before the first command
  robot.command_joint_velocity(JointVector::Zero());
  res.X_WE_final = control::tool_pose(model, robot.read_state().q_rad);
  return res;
}

std::optional<Eigen::Isometry3d> hover_pose(const CameraModel& camera, const Eigen::Vector2d& uv_px,
                                            double table_z_m, double height_m,
                                            const Eigen::Matrix3d& R_WE_now) {
  if (!uv_px.allFinite() || !std::isfinite(height_m)) return std::nullopt;
  const auto p_W = camera.pixel_to_plane(uv_px, table_z_m);
  if (!p_W) return std::nullopt;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = *p_W + Eigen::Vector3d(0.0, 0.0, height_m);
  X.linear() = control::top_down_rotation_closest_to(0.0, R_WE_now);
  return X;
}

}  // namespace clearbag::calib

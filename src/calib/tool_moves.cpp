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

ToolMoveResult move_tool_to(Robot& robot, const control::ArmModel& model,
                            const Eigen::Isometry3d& X_WE_goal, const ToolMoveOptions& options) {
  options.validate();
  ToolMoveResult res;
  if (!X_WE_goal.matrix().allFinite()) {
    res.failure = "the goal is not finite";
    return res;
  }
  control::ControllerConfig cc = options.controller;
  cc.period_s = robot.control_period_s();
  cc.velocity_limit_rad_s =
      cc.velocity_limit_rad_s.cwiseMin(options.velocity_scale * model.velocity_limit_rad_s);
  control::PdController controller(model, cc);
  JointState s = robot.read_state();
  const Eigen::Isometry3d X_WE_start = control::tool_pose(model, s.q_rad);
  if (X_WE_goal.translation().z() < cc.floor_z_m) {
    res.failure = "the goal is below the workspace floor";
    res.X_WE_final = X_WE_start;
    return res;
  }
  const double dist = (X_WE_goal.translation() - X_WE_start.translation()).norm();
  const double angle = control::rotation_angle_between(X_WE_start.linear(), X_WE_goal.linear());
  // The cubic's peak speed is 1.5 x the mean: the duration keeps that within the caps.
  res.duration_s = std::max({options.min_duration_s, 1.5 * dist / options.max_linear_speed_m_s,
                             1.5 * angle / options.max_angular_speed_rad_s});
  const double t0 = s.stamp_s;
  const control::PoseTrajectory traj(X_WE_start, X_WE_goal, t0, res.duration_s);
  while (true) {
    const control::ControlOutput out =
        controller.update(s.q_rad, s.stamp_s, traj.sample(s.stamp_s));
    ++res.cycles;
    for (int i = 0; i < kArmDof; ++i)
      res.max_joint_speed_ratio = std::max(
          res.max_joint_speed_ratio, std::abs(out.qdot_rad_s[i]) / model.velocity_limit_rad_s[i]);
    const double t = s.stamp_s - t0;
    const Eigen::Isometry3d X_WE = out.X_WE;
    const bool close =
        (X_WE.translation() - X_WE_goal.translation()).norm() < options.position_tolerance_m &&
        control::rotation_angle_between(X_WE.linear(), X_WE_goal.linear()) <
            options.angle_tolerance_rad;
    if (t >= res.duration_s && close) {
      res.reached = true;
      break;
    }
    if (t > res.duration_s + options.settle_s) {
      res.failure = "the goal was not reached within the trajectory and settle time";
      break;
    }
    robot.command_joint_velocity(out.qdot_rad_s);
    if (!robot.wait_for_next_cycle()) {
      res.failure = "the robot stopped taking commands";
      break;
    }
    s = robot.read_state();
  }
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

#include "clearbag/control/executor.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

const char* to_string(ExecutorPhase p) {
  switch (p) {
    case ExecutorPhase::kIdle:
      return "idle";
    case ExecutorPhase::kOpen:
      return "open";
    case ExecutorPhase::kPreGrasp:
      return "pre_grasp";
    case ExecutorPhase::kDescend:
      return "descend";
    case ExecutorPhase::kClose:
      return "close";
    case ExecutorPhase::kLift:
      return "lift";
    case ExecutorPhase::kHold:
      return "hold";
    case ExecutorPhase::kDone:
      return "done";
    case ExecutorPhase::kAborted:
      return "aborted";
  }
  return "unknown";
}

const char* to_string(AbortReason r) {
  switch (r) {
    case AbortReason::kNone:
      return "none";
    case AbortReason::kGraspNotFinite:
      return "grasp_not_finite";
    case AbortReason::kStateNotFinite:
      return "state_not_finite";
    case AbortReason::kBelowWorkspaceFloor:
      return "below_workspace_floor";
    case AbortReason::kBeyondReach:
      return "beyond_reach";
    case AbortReason::kOutsideWorkspace:
      return "outside_workspace";
    case AbortReason::kGripperDidNotOpen:
      return "gripper_did_not_open";
    case AbortReason::kPreGraspNotReached:
      return "pre_grasp_not_reached";
    case AbortReason::kGraspPoseNotReached:
      return "grasp_pose_not_reached";
    case AbortReason::kLiftPoseNotReached:
      return "lift_pose_not_reached";
    case AbortReason::kGripperDidNotClose:
      return "gripper_did_not_close";
    case AbortReason::kGripperDidNotSettle:
      return "gripper_did_not_settle";
    case AbortReason::kClosedOnNothing:
      return "closed_on_nothing";
    case AbortReason::kLostWhileLifting:
      return "lost_while_lifting";
    case AbortReason::kLostWhileHolding:
      return "lost_while_holding";
    case AbortReason::kRunTimeLimit:
      return "run_time_limit";
    case AbortReason::kRobotStopped:
      return "robot_stopped";
  }
  return "unknown";
}

namespace {
const char* sentence(AbortReason r) {
  switch (r) {
    case AbortReason::kNone:
      return "";
    case AbortReason::kGraspNotFinite:
      return "grasp pose is not finite";
    case AbortReason::kStateNotFinite:
      return "joint state is not finite";
    case AbortReason::kBelowWorkspaceFloor:
      return "grasp unreachable: below the workspace floor";
    case AbortReason::kBeyondReach:
      return "grasp unreachable: beyond the arm's reach";
    case AbortReason::kOutsideWorkspace:
      return "grasp unreachable: the grasp or the lift point is outside the workspace box";
    case AbortReason::kGripperDidNotOpen:
      return "gripper did not open";
    case AbortReason::kPreGraspNotReached:
      return "did not reach the pre-grasp pose";
    case AbortReason::kGraspPoseNotReached:
      return "did not reach the grasp pose";
    case AbortReason::kLiftPoseNotReached:
      return "did not reach the lift pose";
    case AbortReason::kGripperDidNotClose:
      return "gripper did not close";
    case AbortReason::kGripperDidNotSettle:
      return "gripper did not settle";
    case AbortReason::kClosedOnNothing:
      return "gripper closed on nothing";
    case AbortReason::kLostWhileLifting:
      return "lost the object while lifting";
    case AbortReason::kLostWhileHolding:
      return "lost the object while holding";
    case AbortReason::kRunTimeLimit:
      return "run time limit";
    case AbortReason::kRobotStopped:
      return "robot stopped taking commands";
  }
  return "unknown abort";
}
}  // namespace

std::string abort_message(AbortReason r, const std::string& detail) {
  std::string m = sentence(r);
  if (!detail.empty()) m += " (" + detail + ")";
  return m;
}

namespace {
void require(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    std::ostringstream m;
    m << "ExecutorConfig." << field << ": expected " << expected << ", got " << got;
    throw ConfigError(m.str());
  }
}
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}
}  // namespace

void ExecutorConfig::validate() const {
  require(std::isfinite(pregrasp_height_m) && pregrasp_height_m >= 0.0 && pregrasp_height_m <= 0.5,
          "pregrasp_height_m", "[0, 0.5] m", pregrasp_height_m);
  require(positive(move_duration_s), "move_duration_s", "> 0 s", move_duration_s);
  require(positive(descend_duration_s), "descend_duration_s", "> 0 s", descend_duration_s);
  require(positive(lift_duration_s), "lift_duration_s", "> 0 s", lift_duration_s);
  require(std::isfinite(hold_s) && hold_s >= 0.0, "hold_s", ">= 0 s", hold_s);
  for (int i = 0; i < 3; ++i)
    require(std::isfinite(lift_position_m[i]), "lift_position_m", "finite coordinates in m",
            lift_position_m[i]);
  require(std::isfinite(lift_theta_rad), "lift_theta_rad", "a finite angle", lift_theta_rad);
  require(positive(max_linear_speed_m_s), "max_linear_speed_m_s", "> 0 m/s", max_linear_speed_m_s);
  require(positive(max_angular_speed_rad_s), "max_angular_speed_rad_s", "> 0 rad/s",
          max_angular_speed_rad_s);
  require(std::isfinite(settle_timeout_s) && settle_timeout_s >= 0.0, "settle_timeout_s", ">= 0 s",
          settle_timeout_s);
  require(positive(position_tolerance_m), "position_tolerance_m", "> 0 m", position_tolerance_m);
  require(positive(angle_tolerance_rad), "angle_tolerance_rad", "> 0 rad", angle_tolerance_rad);
  require(positive(open_opening_m), "open_opening_m", "> 0 m", open_opening_m);
  require(positive(open_timeout_s), "open_timeout_s", "> 0 s", open_timeout_s);
  require(positive(close_force_n), "close_force_n", "> 0 N", close_force_n);
  require(positive(close_timeout_s), "close_timeout_s", "> 0 s", close_timeout_s);
  require(positive(gripper_settle_s) && gripper_settle_s < close_timeout_s, "gripper_settle_s",
          "in (0, close_timeout_s) s", gripper_settle_s);
  require(std::isfinite(held_min_opening_m) && held_min_opening_m >= 0.0, "held_min_opening_m",
          ">= 0 m", held_min_opening_m);
  require(std::isfinite(held_min_force_fraction) && held_min_force_fraction > 0.0 &&
              held_min_force_fraction <= 1.0,
          "held_min_force_fraction", "(0, 1]", held_min_force_fraction);
  require(std::isfinite(loss_debounce_s) && loss_debounce_s >= 0.0, "loss_debounce_s", ">= 0 s",
          loss_debounce_s);
  controller.validate();
}

GraspExecutor::GraspExecutor(const ArmModel& model, const ExecutorConfig& config)
    : model_(model),
      config_(config),
      controller_(model_, (config.validate(), config.controller)),
      ws_(model_) {
  log_.reserve(16);
}

void GraspExecutor::start(const GraspPose& grasp, double t_s) {
  grasp_ = grasp;
  log_.clear();
  abort_reason_.clear();
  abort_ = AbortReason::kNone;
  holding_ = false;
  phase_ = ExecutorPhase::kIdle;
  pending_start_ = true;
  start_t_s_ = t_s;
}

void GraspExecutor::enter(ExecutorPhase next, double t_s, const std::string& reason) {
  log_.push_back({t_s, phase_, next, reason});
  phase_ = next;
  phase_start_s_ = t_s;
  gripper_ref_m_ = last_state_.gripper_opening_m;
  gripper_ref_s_ = t_s;
  last_held_s_ = t_s;
}

void GraspExecutor::abort(double t_s, AbortReason reason, const std::string& detail) {
  abort_ = reason;
  abort_reason_ = abort_message(reason, detail);
  enter(ExecutorPhase::kAborted, t_s, abort_reason_);
  log_.back().abort = reason;
}

void GraspExecutor::start_move(const Eigen::Vector3d& p_goal, double theta, double duration_s,
                               double t_s, bool then_carry) {
  Eigen::Isometry3d X_goal = Eigen::Isometry3d::Identity();
  X_goal.translation() = p_goal;
  X_goal.linear() =
      then_carry && config_.turn_before_carrying
          ? top_down_rotation_for_carry(theta, config_.lift_theta_rad, ws_.X_WE.linear(),
                                        last_state_.q_rad[6], model_.lower_rad[6],
                                        model_.upper_rad[6])
          : top_down_rotation_within_wrist_range(theta, ws_.X_WE.linear(), last_state_.q_rad[6],
                                                 model_.lower_rad[6], model_.upper_rad[6]);
  // stretch the move so its peak speeds stay within max_linear/angular_speed
  const double dist = (p_goal - ws_.X_WE.translation()).norm();
  const double angle = rotation_angle_between(ws_.X_WE.linear(), X_goal.linear());
  duration_s = std::max({duration_s, 1.5 * dist / config_.max_linear_speed_m_s,
                         1.5 * angle / config_.max_angular_speed_rad_s});
  traj_ = PoseTrajectory(ws_.X_WE, X_goal, t_s, duration_s);
  move_end_s_ = t_s + duration_s;
  move_duration_s_ = duration_s;
  controller_.reset();
}

bool GraspExecutor::judge_holding(const JointState& s) const {
  return s.gripper_opening_m >= config_.held_min_opening_m ||
         s.gripper_force_n >= config_.held_min_force_fraction * config_.close_force_n;
}

ExecutorCommand GraspExecutor::update(const JointState& state, double t) noexcept {
  ExecutorCommand cmd;
  const GripperCommand open{config_.open_opening_m, config_.close_force_n};
  const GripperCommand closed{0.0, config_.close_force_n};
  const bool finite = state.q_rad.allFinite() && std::isfinite(state.gripper_opening_m) &&
                      std::isfinite(state.gripper_force_n) && std::isfinite(t);
  if (finite) last_state_ = state;

  if (pending_start_) {
    pending_start_ = false;
    if (!grasp_.p_WG.allFinite() || !std::isfinite(grasp_.theta_rad)) {
      abort(start_t_s_, AbortReason::kGraspNotFinite);
    } else if (!finite) {
      abort(start_t_s_, AbortReason::kStateNotFinite);
    } else if (grasp_.p_WG.z() < config_.controller.floor_z_m) {
      abort(
          start_t_s_, AbortReason::kBelowWorkspaceFloor,
          "z = " + fmt(grasp_.p_WG.z()) + " m, floor " + fmt(config_.controller.floor_z_m) + " m");
    } else if ((grasp_.p_WG - model_.p_W_shoulder).norm() > model_.max_reach_m ||
               (config_.lift_position_m - model_.p_W_shoulder).norm() > model_.max_reach_m) {
      abort(start_t_s_, AbortReason::kBeyondReach, "reach " + fmt(model_.max_reach_m) + " m");
    } else if (!config_.workspace.contains(grasp_.p_WG) ||
               !config_.workspace.contains(config_.lift_position_m)) {
      abort(start_t_s_, AbortReason::kOutsideWorkspace);
    } else {
      forward_kinematics(model_, state.q_rad, ws_);
      traj_ = PoseTrajectory(ws_.X_WE, ws_.X_WE, t, 0.0);  // hold where we are
      move_duration_s_ = 0.0;
      controller_.reset();
      enter(ExecutorPhase::kOpen, t, "start");
    }
  }
  if (phase_ != ExecutorPhase::kIdle && !finished() && !finite)
    abort(t, AbortReason::kStateNotFinite);

  if (phase_ == ExecutorPhase::kIdle || finished()) {
    cmd.phase = phase_;
    cmd.finished = finished();
    // done: keep the object; aborted: keep it if we still have it, else stay open
    cmd.gripper = (phase_ == ExecutorPhase::kDone || holding_) ? closed : open;
    return cmd;  // zero velocity
  }

  forward_kinematics(model_, state.q_rad, ws_);
  const ControlOutput out = controller_.update(state.q_rad, t, traj_.sample(t));
  cmd.qdot_rad_s = out.qdot_rad_s;
  cmd.control_status = out.status;
  cmd.speed_ratio = out.speed_ratio;
  const bool at_goal = out.position_error_m < config_.position_tolerance_m &&
                       out.angle_error_rad < config_.angle_tolerance_rad;
  const double in_phase = t - phase_start_s_;
  const auto move_timed_out = [&](AbortReason why) {
    if (t > move_end_s_ + config_.settle_timeout_s) {
      abort(t, why,
            "within " + fmt(t - phase_start_s_) + " s: position error " +
                fmt(out.position_error_m) + " m, angle error " + fmt(out.angle_error_rad) + " rad");
      return true;
    }
    return false;
  };

  switch (phase_) {
    case ExecutorPhase::kOpen:
      cmd.gripper = open;
      if (state.gripper_opening_m >= config_.open_opening_m - 1e-3) {
        start_move(grasp_.p_WG + Eigen::Vector3d(0, 0, config_.pregrasp_height_m), grasp_.theta_rad,
                   config_.move_duration_s, t, /*then_carry=*/true);
        enter(ExecutorPhase::kPreGrasp, t, "gripper open");
      } else if (in_phase > config_.open_timeout_s) {
        abort(t, AbortReason::kGripperDidNotOpen,
              "within " + fmt(config_.open_timeout_s) + " s: opening " +
                  fmt(state.gripper_opening_m) + " m");
      }
      break;
    case ExecutorPhase::kPreGrasp:
      cmd.gripper = open;
      if (t >= move_end_s_ && at_goal) {
        start_move(grasp_.p_WG, grasp_.theta_rad, config_.descend_duration_s, t);
        enter(ExecutorPhase::kDescend, t, "reached pre-grasp");
      } else {
        move_timed_out(AbortReason::kPreGraspNotReached);
      }
      break;
    case ExecutorPhase::kDescend:
      cmd.gripper = open;
      if (t >= move_end_s_ && at_goal) {
        enter(ExecutorPhase::kClose, t, "reached grasp pose");
      } else {
        move_timed_out(AbortReason::kGraspPoseNotReached);
      }
      break;
    case ExecutorPhase::kClose: {
      cmd.gripper = closed;
      if (std::abs(state.gripper_opening_m - gripper_ref_m_) > 1e-4) {
        gripper_ref_m_ = state.gripper_opening_m;
        gripper_ref_s_ = t;
      }
      // settled: the opening has stopped changing, after the fingers actually moved (or pushed)
      const bool moved =
          state.gripper_opening_m < config_.open_opening_m - 1e-3 ||
          state.gripper_force_n >= config_.held_min_force_fraction * config_.close_force_n;
      const bool settled = moved && t - gripper_ref_s_ >= config_.gripper_settle_s;
      if (settled) {
        holding_ = judge_holding(state);
        const std::string what = "opening " + fmt(state.gripper_opening_m) + " m, force " +
                                 fmt(state.gripper_force_n) + " N";
        if (holding_) {
          start_move(config_.lift_position_m, config_.lift_theta_rad, config_.lift_duration_s, t);
          enter(ExecutorPhase::kLift, t, "closed on something (" + what + ")");
        } else if (config_.abort_if_nothing_held) {
          abort(t, AbortReason::kClosedOnNothing, what);
        } else {
          start_move(config_.lift_position_m, config_.lift_theta_rad, config_.lift_duration_s, t);
          enter(ExecutorPhase::kLift, t, "closed, nothing detected (" + what + ")");
        }
      } else if (in_phase > config_.close_timeout_s) {
        abort(t, moved ? AbortReason::kGripperDidNotSettle : AbortReason::kGripperDidNotClose,
              "within " + fmt(config_.close_timeout_s) + " s: opening " +
                  fmt(state.gripper_opening_m) + " m");
      }
      break;
    }
    case ExecutorPhase::kLift:
    case ExecutorPhase::kHold: {
      cmd.gripper = closed;
      const bool lift = phase_ == ExecutorPhase::kLift;
      if (judge_holding(state)) last_held_s_ = t;
      if (holding_ && t - last_held_s_ > config_.loss_debounce_s) {
        holding_ = false;
        abort(t, lift ? AbortReason::kLostWhileLifting : AbortReason::kLostWhileHolding);
      } else if (lift) {
        if (t >= move_end_s_ && at_goal)
          enter(ExecutorPhase::kHold, t, "reached lift pose");
        else
          move_timed_out(AbortReason::kLiftPoseNotReached);
      } else if (in_phase >= config_.hold_s) {
        enter(ExecutorPhase::kDone, t, "held for " + fmt(in_phase) + " s");
      }
      break;
    }
    default:
      break;
  }
  if (finished()) {
    cmd.qdot_rad_s.setZero();
    cmd.speed_ratio = 0.0;
  }
  cmd.phase = phase_;
  cmd.finished = finished();
  if (!cmd.finished) cmd.move_duration_s = move_duration_s_;
  return cmd;
}

ExecutionResult run_grasp(Robot& robot, GraspExecutor& executor, const GraspPose& grasp,
                          double max_time_s, const CycleObserver& observer) {
  ExecutionResult res;
  executor.set_control_period(robot.control_period_s());
  JointState s = robot.read_state();
  const double t0 = s.stamp_s;
  executor.start(grasp, t0);
  bool robot_stopped = false;
  while (true) {
    const ExecutorCommand cmd = executor.update(s, s.stamp_s);
    ++res.status_counts[static_cast<int>(cmd.control_status)];
    ++res.cycles;
    res.max_joint_speed_ratio = std::max(res.max_joint_speed_ratio, cmd.speed_ratio);
    robot.command_joint_velocity(cmd.qdot_rad_s);
    robot.command_gripper(cmd.gripper);
    if (observer) observer(cmd, s);
    if (cmd.finished) break;
    if (!robot.wait_for_next_cycle()) {
      robot_stopped = true;
      break;
    }
    s = robot.read_state();
    if (s.stamp_s - t0 > max_time_s) break;
  }
  res.final_phase = executor.phase();
  res.transitions = executor.transitions();
  res.abort_reason = executor.abort_reason();
  res.abort = executor.abort();
  if (!executor.finished()) {
    res.final_phase = ExecutorPhase::kAborted;
    res.abort = robot_stopped ? AbortReason::kRobotStopped : AbortReason::kRunTimeLimit;
    res.abort_reason = abort_message(res.abort, robot_stopped ? "" : fmt(max_time_s) + " s");
    PhaseTransition tr{s.stamp_s, executor.phase(), ExecutorPhase::kAborted, res.abort_reason,
                       res.abort};
    res.transitions.push_back(tr);
    robot.command_joint_velocity(JointVector::Zero());
  }
  res.success = res.final_phase == ExecutorPhase::kDone;
  res.duration_s = s.stamp_s - t0;
  return res;
}

}  // namespace clearbag::control

#pragma once
/// The grasp executor: the paper's sequence as a small state machine over the Robot interface.
///
///   open -> pre_grasp -> descend -> close -> lift -> hold -> done        (any phase -> aborted)
///
/// open the gripper; move above the grasp (pre-grasp, pregrasp_height_m over p_WG); descend to the
/// grasp; close with a force limit; lift to (0.6, 0.2, 0.5) m with theta = 0; hold. Each arm motion
/// is a cubic + SO(3) PoseTrajectory from the measured tool pose, tracked by the PD controller.
/// Every phase has a timeout and aborts with a reason; the log of phase transitions (time, from,
/// to, reason) lets a caller tell "closed on nothing" from "lost the object while lifting".
///
/// Steppable: update(joint_state, t) -> command, so a ROS node can call it at its own rate;
/// run_grasp() is the convenience loop over a Robot. "Holding something" is judged from the
/// gripper's opening and force in JointState.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/grasp.hpp"
#include "clearbag/core/robot.hpp"

namespace clearbag::control {

/// Where the grasp sequence is: the paper's phases in order, then done or aborted.
enum class ExecutorPhase {
  kIdle,
  kOpen,
  kPreGrasp,
  kDescend,
  kClose,
  kLift,
  kHold,
  kDone,
  kAborted
};
/// "idle", "open", "pre_grasp", "descend", "close", "lift", "hold", "done", "aborted".
const char* to_string(ExecutorPhase phase);

/// Why the sequence aborted (kNone while it has not). Everything that judges an outcome reads
/// this; the text of an abort (abort_message) is for people and may change freely.
enum class AbortReason {
  kNone,
  kGraspNotFinite,       ///< the grasp pose has a NaN or infinity
  kStateNotFinite,       ///< a joint state with a NaN or infinity
  kBelowWorkspaceFloor,  ///< grasp below ControllerConfig::floor_z_m
  kBeyondReach,          ///< grasp or lift pose beyond the arm's reach
  kOutsideWorkspace,     ///< grasp or lift point outside ExecutorConfig::workspace
  kGripperDidNotOpen,    ///< open: the opening did not reach open_opening_m in time
  kPreGraspNotReached,   ///< pre-grasp move: not at the pose within its time
  kGraspPoseNotReached,  ///< descent: not at the pose within its time
  kLiftPoseNotReached,   ///< lift: not at the pose within its time
  kGripperDidNotClose,   ///< close: the fingers never moved
  kGripperDidNotSettle,  ///< close: the opening kept changing
  kClosedOnNothing,      ///< close: settled with nothing between the fingers
  kLostWhileLifting,     ///< lift: the held object was lost
  kLostWhileHolding,     ///< hold: the held object was lost
  kRunTimeLimit,         ///< run_grasp: the whole run's time limit passed
  kRobotStopped,         ///< run_grasp: the robot stopped taking commands
};
inline constexpr int kAbortReasonCount = 17;
/// A stable snake_case name ("closed_on_nothing", ...), for records and logs.
const char* to_string(AbortReason reason);
/// The sentence for people: the reason's text, then the detail in parentheses when given
/// ("gripper closed on nothing (opening 0 m, force 0 N)").
std::string abort_message(AbortReason reason, const std::string& detail = "");

/// Settings of the sequence. Times [s], lengths [m], forces [N]. validate() names the bad field.
struct ExecutorConfig {
  double pregrasp_height_m = 0.10;  ///< pre-grasp point above p_WG
  double move_duration_s = 8.0;     ///< trajectory to the pre-grasp (paper: 10 s per move)
  /// The descent and the lift: 2 s and 5.5 s (about the time the lift's ~0.53 m needs at
  /// max_linear_speed_m_s): they meet the trials' speed target and keep the calibration
  /// (docs/design/episode_speed.md).
  double descend_duration_s = 2.0;  ///< pre-grasp to grasp
  double lift_duration_s = 5.5;     ///< grasp to the lift pose
  double hold_s = 2.0;              ///< hold at the lift pose before done
  /// End point of the lift in W [m]; set from the robot cell (apply_cell, RobotCell::lift_p_WE).
  Eigen::Vector3d lift_position_m = RobotCell{}.lift_p_WE;
  /// Box of the tool point: a grasp or lift point outside it aborts at the start (apply_cell).
  WorkspaceBox workspace;
  double lift_theta_rad = 0.0;  ///< yaw at the lift pose
  /// Pick the grasp's half turn (theta or theta + pi) so that the turn to lift_theta_rad while
  /// carrying is the shorter one (top_down_rotation_for_carry): the wrist turns before it holds
  /// anything, and the lift turns at most a quarter turn. On by default. Off: the half turn
  /// nearer the arm's orientation at the start, which from
  /// q_neutral (j6 at 3.32 rad, 1.4 rad from its limit) leaves about half the lifts a turn of more
  /// than 1.6 rad with the bag hanging.
  bool turn_before_carrying = true;
  /// A move lasts at least long enough that the cubic's peak speeds (1.5 x distance / duration)
  /// stay below these, so the joint saturation rarely has to act [m/s], [rad/s].
  double max_linear_speed_m_s = 0.15;
  double max_angular_speed_rad_s = 0.45;  ///< j5 and j6 saturate at 0.5 rad/s
  double settle_timeout_s = 3.0;          ///< a move may overrun its trajectory by this much
  double position_tolerance_m = 0.002;    ///< a move is done when |e_p| is below this ...
  double angle_tolerance_rad = 0.02;      ///< ... and the angle error below this
  double open_opening_m = 0.042;          ///< commanded opening when open
  double open_timeout_s = 3.0;            ///< time for the gripper to open
  double close_force_n = 10.0;            ///< force limit while closing and holding
  double close_timeout_s = 3.0;           ///< time for the gripper to close and settle
  double gripper_settle_s = 0.2;          ///< opening unchanged (within 0.1 mm) this long = settled
  double held_min_opening_m = 0.0005;     ///< holding if the closed opening stays above this ...
  double held_min_force_fraction = 0.5;   ///< ... or the force reaches this share of close_force_n
  double loss_debounce_s = 0.05;      ///< "lost the object" only after this long without holding
  bool abort_if_nothing_held = true;  ///< abort after close when nothing is between the fingers
  ControllerConfig controller;        ///< PD gains and limits (period_s is set from the robot)
  void validate() const;
};

/// One entry of the phase log.
struct PhaseTransition {
  double t_s = 0.0;  ///< time of the transition [s]
  ExecutorPhase from = ExecutorPhase::kIdle, to = ExecutorPhase::kIdle;
  std::string
      reason;  ///< why ("gripper open", "reached pre-grasp", "lost the object while lifting" ...)
  AbortReason abort = AbortReason::kNone;  ///< the typed reason of a transition to kAborted
};

/// What the executor asks the robot to do this cycle.
struct ExecutorCommand {
  JointVector qdot_rad_s = JointVector::Zero();  ///< finite, within limits; zero when finished
  GripperCommand gripper;
  ExecutorPhase phase = ExecutorPhase::kIdle;
  ControlStatus control_status = ControlStatus::kOk;
  double speed_ratio = 0.0;  ///< max |qdot_i| / limit_i
  /// Duration of the last move started [s], after the speed caps stretched it (in kLift: the
  /// lift's); 0 before the first move and once finished.
  double move_duration_s = 0.0;
  bool finished = false;  ///< done or aborted
};

/// The state machine. Const model and config; the phase, trajectory and log are its state.
class GraspExecutor {
 public:
  /// Validates config (throws ConfigError).
  GraspExecutor(const ArmModel& model, const ExecutorConfig& config = {});
  /// Starts the sequence for a grasp at time t_s [s] (clears the log). A non-finite grasp aborts at
  /// the first update with that reason.
  void start(const GraspPose& grasp, double t_s);
  /// One cycle: the measured state at time t_s [s] -> the command. Never throws.
  ExecutorCommand update(const JointState& state, double t_s) noexcept;
  /// Sets the control period [s] (the robot's). False if not in (0, 0.1].
  bool set_control_period(double period_s) noexcept { return controller_.set_period_s(period_s); }

  ExecutorPhase phase() const { return phase_; }
  bool finished() const {
    return phase_ == ExecutorPhase::kDone || phase_ == ExecutorPhase::kAborted;
  }
  const std::vector<PhaseTransition>& transitions() const { return log_; }
  /// The abort's text (abort_message of abort()), empty while not aborted.
  const std::string& abort_reason() const { return abort_reason_; }
  AbortReason abort() const { return abort_; }
  const ExecutorConfig& config() const { return config_; }
  /// Duration of the last move started [s], after the speed caps (ExecutorCommand::move_duration_s,
  /// also once finished); 0 before the first move.
  double move_duration_s() const { return move_duration_s_; }
  /// Last judgement of "something between the fingers".
  bool holding() const { return holding_; }

 private:
  void enter(ExecutorPhase next, double t_s, const std::string& reason);
  void abort(double t_s, AbortReason reason, const std::string& detail = "");
  /// then_carry: the pre-grasp's move, whose half turn is chosen for the lift
  /// (turn_before_carrying).
  void start_move(const Eigen::Vector3d& p_goal, double theta, double duration_s, double t_s,
                  bool then_carry = false);
  bool judge_holding(const JointState& s) const;

  ArmModel model_;
  ExecutorConfig config_;
  PdController controller_;
  KinematicsWorkspace ws_;
  GraspPose grasp_;
  ExecutorPhase phase_ = ExecutorPhase::kIdle;
  double phase_start_s_ = 0.0;
  PoseTrajectory traj_;
  double move_end_s_ = 0.0;
  double move_duration_s_ = 0.0;  ///< the current move's duration after the caps
  bool pending_start_ = false;
  double start_t_s_ = 0.0;
  std::vector<PhaseTransition> log_;
  std::string abort_reason_;
  AbortReason abort_ = AbortReason::kNone;
  bool holding_ = false;
  double last_held_s_ = 0.0;
  double gripper_ref_m_ = 0.0, gripper_ref_s_ = 0.0;
  JointState last_state_;
};

/// Result of run_grasp().
struct ExecutionResult {
  bool success = false;  ///< reached done (the object lifted and held)
  ExecutorPhase final_phase = ExecutorPhase::kIdle;
  AbortReason abort = AbortReason::kNone;  ///< kNone on success
  std::string abort_reason;                ///< abort_message(abort, ...); empty on success
  std::vector<PhaseTransition> transitions;
  double duration_s = 0.0;
  std::array<int, kControlStatusCount> status_counts{};
  double max_joint_speed_ratio = 0.0;
  int cycles = 0;
};

/// Called once per control cycle of run_grasp(), after the command was sent, with that command and
/// the joint state it was computed from (recorders, ground-truth bookkeeping, contact checks).
using CycleObserver = std::function<void(const ExecutorCommand&, const JointState&)>;

/// Runs the sequence on a robot until done, aborted, the robot stops, or max_time_s [s] passes
/// (abort "run time limit"). Sets the executor's control period from the robot. `observer` (may
/// be empty) sees every cycle.
ExecutionResult run_grasp(Robot& robot, GraspExecutor& executor, const GraspPose& grasp,
                          double max_time_s = 120.0, const CycleObserver& observer = {});

}  // namespace clearbag::control

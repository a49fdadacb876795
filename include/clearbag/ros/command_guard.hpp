#pragma once
/// The last line of defence between any controller and the real arm.
///
/// Every joint velocity command the ROS robot adapter publishes passes through a CommandGuard. It
/// never lets a NaN or an over-limit velocity through, and it latches a safe stop (zero velocity
/// for stop_hold_s, then silence, so Sawyer's own 0.2 s command timeout also holds the arm) when
/// the joint states go stale, when a state or command is not finite, when a joint is outside its
/// position limits, or when a stop is requested (SIGINT, the stop topic). Pure logic on plain
/// values: no ROS, no clock of its own (the caller passes the time), so it is unit-tested directly.

#include <optional>
#include <string>

#include "clearbag/core/robot.hpp"

namespace clearbag::ros {

/// Settings of the guard. Times in seconds.
struct CommandGuardConfig {
  double joint_state_timeout_s =
      0.1;  ///< stop when the newest valid joint state is older [s] (> 0)
  double command_timeout_s =
      0.1;  ///< command zero when the controller's last command is older [s] (> 0)
  /// Fraction of each joint's velocity limit allowed, (0, 1]: 0.3 for bring-up; 1.0 gives the
  /// paper's speeds (its saturation (2, 2, 2, 1, 1, 0.5, 0.5) rad/s, capped by Sawyer's limits).
  double velocity_scale = 0.3;
  double position_margin_rad =
      0.02;  ///< inside this distance of a limit, motion toward it is zeroed [rad] (>= 0)
  double limit_violation_tol_rad =
      0.01;  ///< stop when a joint is beyond a limit by more [rad] (>= 0)
  double stop_hold_s =
      0.1;  ///< after a stop, publish zero velocity this long, then go quiet [s] (>= 0)

  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// What the guard did this cycle. The kStopped* values latch until reset().
enum class GuardStatus {
  kOk,                      ///< command passed unchanged
  kClamped,                 ///< command scaled down to the velocity limits
  kNearLimit,               ///< motion toward a near position limit zeroed on some joints
  kNoCommand,               ///< no (recent) controller command: zero velocity
  kStoppedStaleJointState,  ///< latched: joint states stopped arriving
  kStoppedNonFinite,        ///< latched: NaN or inf in the command
  kStoppedLimitViolation,   ///< latched: a joint is outside its position limits
  kStoppedRequested,        ///< latched: stop requested (SIGINT, stop topic)
  kStoppedRobotState,       ///< latched: the robot reported an E-stop, disable, error or collision
};
const char* to_string(GuardStatus s);
inline bool is_stopped(GuardStatus s) { return s >= GuardStatus::kStoppedStaleJointState; }

/// Inputs of one guard cycle. Times on one monotonic clock [s].
struct GuardInput {
  double now_s = 0.0;                     ///< time of this cycle
  std::optional<JointState> state;        ///< newest valid joint state, if any was ever received
  double state_received_s = 0.0;          ///< when it arrived
  std::optional<JointVector> qdot_rad_s;  ///< the controller's newest command, if any
  double command_received_s = 0.0;        ///< when it was given
  bool stop_requested = false;            ///< latch a stop now
  bool robot_stopped = false;             ///< the robot's own state forbids motion: latch now
};

/// Output of one guard cycle.
struct GuardOutput {
  JointVector qdot_rad_s = JointVector::Zero();  ///< the command to publish (finite, within limits)
  GuardStatus status = GuardStatus::kNoCommand;
  bool publish = true;  ///< false once a stop has been held for stop_hold_s: publish nothing
};

/// The guard: a const model (config and limits) plus its latch.
class CommandGuard {
 public:
  /// Limits in JointVector order [rad], [rad/s]. Throws ConfigError when config is invalid, a
  /// limit is not finite, lower >= upper, or a velocity limit is not positive.
  CommandGuard(const CommandGuardConfig& config, const JointVector& lower_rad,
               const JointVector& upper_rad, const JointVector& velocity_limit_rad_s);

  /// One cycle. Never throws.
  GuardOutput step(const GuardInput& in);

  /// True once a stop has latched.
  bool stopped() const { return stopped_; }
  /// Why the guard stopped (kOk while not stopped).
  GuardStatus stop_reason() const { return stop_reason_; }
  /// Clears the latch (only on an explicit operator action, e.g. a new start signal).
  void reset();

  const CommandGuardConfig& config() const { return config_; }
  /// The velocity bound actually enforced: velocity_scale x the joint limits [rad/s].
  const JointVector& max_velocity_rad_s() const { return vmax_; }

 private:
  GuardOutput stop(GuardStatus reason, double now_s);

  CommandGuardConfig config_;
  JointVector lower_, upper_, vmax_;
  bool stopped_ = false;
  GuardStatus stop_reason_ = GuardStatus::kOk;
  double stop_time_s_ = 0.0;
};

}  // namespace clearbag::ros

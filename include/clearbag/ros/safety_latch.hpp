#pragma once
/// The robot-state safety latch of the control node: plain values, no ROS, no clock of its own.
///
/// Sawyer reports its state on /robot/state (intera_core_msgs/RobotAssemblyState: enabled,
/// stopped, error, estop_button, estop_source) and collisions on
/// /robot/limb/right/collision_detection_state. Any E-stop, disable, error or collision latches:
/// the node commands zero, its behaviour's clock stops, and nothing moves again until the robot
/// reports enabled and clear AND a new explicit start arrives. A start while the robot is not
/// ready is refused (and does not count later).

#include <cstdint>
#include <string>

namespace clearbag::ros {

/// Why the robot may not move, from its own reports. kNone: it may.
enum class RobotStopCause : std::uint8_t {
  kNone = 0,
  kNoRobotState,  ///< no /robot/state received yet
  kEstop,         ///< stopped (E-stop asserted: button, fault, or engine)
  kError,         ///< an assembly component reports an error
  kDisabled,      ///< motors not enabled
  kCollision,     ///< collision detected
};
/// "none", "no_robot_state", "estop", "error", "disabled", "collision".
const char* to_string(RobotStopCause cause);

/// The fields of RobotAssemblyState that matter here (a plain copy of the message).
struct RobotAssembly {
  bool enabled = false;
  bool stopped = false;
  bool error = false;
  std::uint8_t estop_button = 0;  ///< ESTOP_BUTTON_*: 0 unpressed, 1 pressed, 2 unknown, 3 released
  std::uint8_t estop_source = 0;  ///< ESTOP_SOURCE_*: 0 none, 1 user, 2 unknown, 3 fault, 4 engine
};

/// The first reason in the order E-stop, error, disabled (kNone when enabled and clear). A
/// pressed button counts as an E-stop even before `stopped` follows it.
RobotStopCause stop_cause(const RobotAssembly& s);

/// The latch. Feed it every report; ask it whether a start may clear it.
class SafetyLatch {
 public:
  /// require_robot_state: before the first /robot/state the robot counts as not ready
  /// (kNoRobotState); false only for stand-ins that do not publish it.
  explicit SafetyLatch(bool require_robot_state = true);

  /// A /robot/state report. Returns true when this report latched (it was not latched before).
  bool on_robot_state(const RobotAssembly& s);
  /// A collision report (true = in collision). Returns true when this report latched.
  bool on_collision(bool in_collision);
  /// An explicit start: clears the latch and returns true only when the robot's latest reports
  /// allow motion; otherwise leaves everything as it was and returns false.
  bool request_start();

  /// Latched: motion is not allowed until a start clears it.
  bool latched() const { return latched_; }
  /// What latched it (kNone when not latched).
  RobotStopCause latch_cause() const { return latch_cause_; }
  /// Why the robot may not move now, from its latest reports (kNone: it may).
  RobotStopCause current_cause() const;

 private:
  bool require_robot_state_;
  bool have_state_ = false;
  RobotStopCause state_cause_ = RobotStopCause::kNoRobotState;
  bool in_collision_ = false;
  bool latched_ = false;
  RobotStopCause latch_cause_ = RobotStopCause::kNone;
  bool latch(RobotStopCause cause);
};

}  // namespace clearbag::ros

#include "clearbag/ros/safety_latch.hpp"

namespace clearbag::ros {

const char* to_string(RobotStopCause cause) {
  switch (cause) {
    case RobotStopCause::kNone:
      return "none";
    case RobotStopCause::kNoRobotState:
      return "no_robot_state";
    case RobotStopCause::kEstop:
      return "estop";
    case RobotStopCause::kError:
      return "error";
    case RobotStopCause::kDisabled:
      return "disabled";
    case RobotStopCause::kCollision:
      return "collision";
  }
  return "unknown";
}

RobotStopCause stop_cause(const RobotAssembly& s) {
  constexpr std::uint8_t kButtonPressed = 1;
  if (s.stopped || s.estop_button == kButtonPressed) return RobotStopCause::kEstop;
  if (s.error) return RobotStopCause::kError;
  if (!s.enabled) return RobotStopCause::kDisabled;
  return RobotStopCause::kNone;
}

SafetyLatch::SafetyLatch(bool require_robot_state) : require_robot_state_(require_robot_state) {}

RobotStopCause SafetyLatch::current_cause() const {
  if (!have_state_ && require_robot_state_) return RobotStopCause::kNoRobotState;
  if (have_state_ && state_cause_ != RobotStopCause::kNone) return state_cause_;
  if (in_collision_) return RobotStopCause::kCollision;
  return RobotStopCause::kNone;
}

bool SafetyLatch::latch(RobotStopCause cause) {
  if (latched_ || cause == RobotStopCause::kNone) return false;
  latched_ = true;
  latch_cause_ = cause;
  return true;
}

bool SafetyLatch::on_robot_state(const RobotAssembly& s) {
  have_state_ = true;
  state_cause_ = stop_cause(s);
  return latch(state_cause_);
}

bool SafetyLatch::on_collision(bool in_collision) {
  in_collision_ = in_collision;
  return in_collision ? latch(RobotStopCause::kCollision) : false;
}

bool SafetyLatch::request_start() {
  if (current_cause() != RobotStopCause::kNone) return false;
  latched_ = false;
  latch_cause_ = RobotStopCause::kNone;
  return true;
}

}  // namespace clearbag::ros

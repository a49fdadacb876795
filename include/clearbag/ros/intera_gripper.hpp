#pragma once
/// The bridge between clearbag's gripper commands and Intera's IO interface for Sawyer's electric
/// gripper: a clearbag::GripperCommand becomes an intera_core_msgs/IOComponentCommand ("set" of
/// the signal position_m, JSON args) for /io/end_effector/<gripper>/command, and the device state
/// (intera_core_msgs/IODeviceStatus on /io/end_effector/<gripper>/state) gives the opening and force.
///
/// Signal names (position_m, position_response_m, force_response_n) and the 0..0.041667 m range
/// are those of Intera's electric gripper as its Python SDK uses them; not verified on a robot here.

#include <intera_core_msgs/IOComponentCommand.h>
#include <intera_core_msgs/IODeviceStatus.h>

#include <optional>
#include <string>

#include "clearbag/core/robot.hpp"

namespace clearbag::ros {

/// Topics and range of the Intera gripper. validate() throws ConfigError naming the field.
struct InteraGripperConfig {
  std::string command_topic = "/io/end_effector/right_gripper/command";  ///< IOComponentCommand
  std::string state_topic = "/io/end_effector/right_gripper/state";      ///< IODeviceStatus
  double min_position_m = 0.0;       ///< smallest commanded opening [m]
  double max_position_m = 0.041667;  ///< largest commanded opening [m] (Intera's electric gripper)
  void validate() const;
};

/// The "set position_m" command for `command` (opening clamped to [min, max]), stamped stamp_s.
/// nullopt when the opening is NaN or infinite (nothing is sent then). The force limit is not
/// translated: Intera's gripper uses its own holding force.
std::optional<intera_core_msgs::IOComponentCommand> intera_gripper_command(const GripperCommand& command,
                                                                           double stamp_s,
                                                                           const InteraGripperConfig& config);

/// What the gripper reports; a field is empty when its signal is absent.
struct InteraGripperReading {
  std::optional<double> opening_m;  ///< position_response_m [m]
  std::optional<double> force_n;    ///< force_response_n [N]
  bool ready = false;               ///< the device status tag is "ready"
};

/// Reads the gripper's signals from a device status. Returns nullopt (the message is rejected)
/// when a signal it reads holds malformed JSON or a non-finite number.
std::optional<InteraGripperReading> intera_gripper_reading(const intera_core_msgs::IODeviceStatus& status);

}  // namespace clearbag::ros

#pragma once
/// The bridge between clearbag's gripper commands and Intera's IO interface for Sawyer's electric
/// gripper: a clearbag::GripperCommand becomes an intera_core_msgs/IOComponentCommand ("set" of
/// the signal position_m, JSON args) for /io/end_effector/<gripper>/command, and the device state
/// (intera_core_msgs/IODeviceStatus on /io/end_effector/<gripper>/state) gives the opening and
/// force.
///
/// Signal names (position_m, position_response_m, force_response_n) and the 0..0.041667 m range
/// are those of Intera's electric gripper as its Python SDK uses them; not verified on a robot
/// here.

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
  /// "electric" (Rethink's electric gripper: position_m, holding_force_n, calibrate) or
  /// "clicksmart" (a ClickSmart gripper: one boolean signal, grip_signal, true = closed; its
  /// device is named by its id, set the two topics to /io/end_effector/<id>/command and /state).
  std::string device = "electric";
  std::string grip_signal = "grip";  ///< clicksmart: the endpoint's grip signal name
  /// clicksmart: a command opening below this closes the gripper (grip true) [m].
  double grip_below_m = 0.02;
  /// electric: send `calibrate` when the gripper reports is_calibrated false (a start waits
  /// until it is ready: calibrated, no error, not moving).
  bool calibrate_on_start = true;
  double max_holding_force_n =
      10.0;  ///< holding_force_n is the command's force, clamped to [0, this] [N]
  void validate() const;
};

/// The "set position_m" command for `command` (opening clamped to [min, max]), stamped stamp_s.
/// nullopt when the opening is NaN or infinite (nothing is sent then). electric: signals
/// position_m and holding_force_n (the command's max_force_n, clamped: the force the gripper keeps
/// applying once the move ends or its moving-force threshold trips); clicksmart: grip_signal
/// (true when the opening is below grip_below_m).
std::optional<intera_core_msgs::IOComponentCommand> intera_gripper_command(
    const GripperCommand& command, double stamp_s, const InteraGripperConfig& config);

/// The "set calibrate true" command (electric gripper), stamped stamp_s.
intera_core_msgs::IOComponentCommand intera_gripper_calibrate_command(double stamp_s);

/// What the gripper reports; a field is empty when its signal is absent.
struct InteraGripperReading {
  std::optional<double> opening_m;  ///< position_response_m [m]
  std::optional<double> force_n;    ///< force_response_n [N]
  std::optional<bool> is_calibrated, is_moving, has_error,
      gripping;               ///< electric's flags; gripping: is_gripping or grip
  bool device_ready = false;  ///< the device status tag is "ready"
  /// As intera_interface: electric: calibrated, no error and not moving (and the device ready);
  /// a device without those signals (ClickSmart): the device status tag is "ready".
  bool ready = false;
};

/// Reads the gripper's signals from a device status. Returns nullopt (the message is rejected)
/// when a signal it reads holds malformed JSON or a non-finite number.
std::optional<InteraGripperReading> intera_gripper_reading(
    const intera_core_msgs::IODeviceStatus& status);

}  // namespace clearbag::ros

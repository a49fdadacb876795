#pragma once
/// Every setting of the control module in one struct: the executor (with the PD controller's gains
/// and limits inside it), the de-noiser, and the kinematic robot. Defaults are the paper's where it
/// gives one; see docs/control.md for the table of fields, units and ranges.

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/core/robot_description.hpp"

namespace clearbag::control {

/// The control module's settings: tool length, executor (PD controller inside), de-noiser and
/// kinematic robot.
struct ControlConfig {
  double tool_length_m =
      kDefaultToolLengthM;               ///< right_hand flange to fingertip centre [m], [0, 0.5]
  ExecutorConfig executor;               ///< sequence timing, gripper, and `controller`
  DenoiserConfig denoiser;               ///< window, neighbour radius, theta bins, early decision
  KinematicRobotConfig kinematic_robot;  ///< the offline robot
  /// Validates every part; the ConfigError names the struct and field.
  void validate() const;
};

}  // namespace clearbag::control

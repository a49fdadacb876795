#pragma once
/// Every setting of the control module in one struct: the executor (with the PD controller's gains
/// and limits inside it), the de-noiser, and the kinematic robot. Defaults are the paper's where it
/// gives one; see docs/control.md for the table of fields, units and ranges.

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/core/robot_description.hpp"

namespace clearbag::control {

/// The control module's settings: tool length, executor (PD controller inside), de-noiser and
/// kinematic robot.
struct ControlConfig {
  /// The robot cell: tool length, table, grasp plane, floor, lift point, workspace box. Read first:
  /// it sets the executor's floor, lift point, grasp plane and box (apply_cell), which explicit
  /// executor fields then override.
  RobotCell cell;
  ExecutorConfig executor;               ///< sequence timing, gripper, and `controller`
  DenoiserConfig denoiser;               ///< window, neighbour radius, theta bins, early decision
  KinematicRobotConfig kinematic_robot;  ///< the offline robot
  /// Validates every part; the ConfigError names the struct and field.
  void validate() const;
};

}  // namespace clearbag::control

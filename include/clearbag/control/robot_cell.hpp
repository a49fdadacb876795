#pragma once
/// The robot cell: where the tool point is on the arm, where the table is, and the box the
/// fingertips may reach. One validated description read by the controller (its floor), the
/// executor (grasp plane, lift point, the workspace box), the ROS nodes and the simulated world
/// (its table top), so the simulated table sits where the configured one is (docs/frames.md,
/// "The robot cell").
///
/// Every height is of the tool point E (the centre between the fingertip pads, tool_length_m
/// beyond the right_hand flange H along z_H) in the base frame W. In a top-down grasp z_H points
/// down, so p_WH = p_WE + (0, 0, tool_length_m): a flange height is a fingertip height plus the
/// tool length.
///
/// Presets:
///  - "clearbag" (the default): the grasp plane E at z_W = -0.015 m, the plane of the paper's
///    image-centre point c = (0.545, 0.086, -0.015) m, applied to the fingertips; the table top
///    13 mm below it (the pad ends 3 mm above the table). The simulated world, its calibration
///    and every simulated trial use these numbers.
///  - "paper": the authors' set-up, whose kinematics end at the flange: their grasp z = -0.015 m
///    and lift point (0.6, 0.2, 0.5) m are flange heights. The preset puts E tool_length_m lower
///    (grasp E at -0.015 - tool_length_m, lift E at 0.5 - tool_length_m), so the flange goes
///    exactly where the authors' flange went; table and floor keep their offsets to the grasp.

#include <Eigen/Core>
#include <string>

namespace clearbag::control {

/// The box of allowed tool-point positions in W [m] (closed).
struct WorkspaceBox {
  Eigen::Vector3d min_W{0.20, -0.50, -0.25};
  Eigen::Vector3d max_W{1.00, 0.60, 0.70};
  bool contains(const Eigen::Vector3d& p_WE) const {
    return (p_WE.array() >= min_W.array()).all() && (p_WE.array() <= max_W.array()).all();
  }
};

/// The cell. Lengths [m], in W. validate() names the bad field.
struct RobotCell {
  /// right_hand flange H to the fingertip centre E along z_H [m], [0, 0.5].
  double tool_length_m = 0.15;
  /// Height of the table top [m].
  double table_z_m = -0.028;
  /// Height of E when the fingers close on the film: the grasp plane [m]. The camera models map a
  /// pixel without depth onto this plane (the vision node's camera_model.grasp_z_m defaults to it).
  double grasp_z_m = -0.015;
  /// Lowest height of E the controller allows [m] (>= table_z_m - 0.02, <= grasp_z_m).
  double floor_z_m = -0.020;
  /// Where E goes to lift the bag [m] (the paper's lift pose, for E).
  Eigen::Vector3d lift_p_WE{0.6, 0.2, 0.5};
  /// Box of the tool point: a grasp or lift outside it is refused before anything moves.
  WorkspaceBox workspace;

  /// Throws ConfigError naming the field ("RobotCell.<field>: ...").
  void validate() const;
  /// Flange height for a top-down tool point height [m]: z + tool_length_m.
  double flange_z_for(double tool_z_m) const { return tool_z_m + tool_length_m; }
};

/// "clearbag" or "paper" (see above) with tool length tool_length_m [m]. Throws ConfigError for
/// another name or a tool length outside [0, 0.5].
RobotCell robot_cell_preset(const std::string& name, double tool_length_m = 0.15);

/// The preset names robot_cell_preset accepts.
inline constexpr const char* kRobotCellPresets = "clearbag | paper";

struct ExecutorConfig;
/// Writes the cell into the executor's settings: the controller's floor, the lift point and the
/// workspace box (validates the cell first: throws ConfigError).
void apply_cell(const RobotCell& cell, ExecutorConfig& executor);

}  // namespace clearbag::control

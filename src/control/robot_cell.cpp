#include "clearbag/control/robot_cell.hpp"

#include <cmath>
#include <sstream>

#include "clearbag/control/executor.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

namespace {
void require(bool ok, const std::string& field, const std::string& expected, double value) {
  if (ok) return;
  std::ostringstream os;
  os << "RobotCell." << field << " = " << value << ": expected " << expected;
  throw ConfigError(os.str());
}
}  // namespace

void RobotCell::validate() const {
  require(std::isfinite(tool_length_m) && tool_length_m >= 0.0 && tool_length_m <= 0.5,
          "tool_length_m", "[0, 0.5] m", tool_length_m);
  require(std::isfinite(table_z_m), "table_z_m", "a finite height in m", table_z_m);
  require(std::isfinite(grasp_z_m) && grasp_z_m >= table_z_m, "grasp_z_m",
          "finite and >= table_z_m (the fingertips close above the table)", grasp_z_m);
  require(std::isfinite(floor_z_m) && floor_z_m <= grasp_z_m && floor_z_m >= table_z_m - 0.02,
          "floor_z_m", "in [table_z_m - 0.02, grasp_z_m] m", floor_z_m);
  for (int i = 0; i < 3; ++i) {
    const std::string axis(1, "xyz"[i]);
    require(workspace.min_W.allFinite() && workspace.max_W.allFinite() &&
                workspace.min_W[i] < workspace.max_W[i],
            "workspace.min_W." + axis, "finite and < workspace.max_W." + axis, workspace.min_W[i]);
  }
  require(lift_p_WE.allFinite() && workspace.contains(lift_p_WE), "lift_p_WE.z",
          "finite and inside the workspace box", lift_p_WE.z());
  require(workspace.min_W.z() <= grasp_z_m && grasp_z_m <= workspace.max_W.z(), "grasp_z_m",
          "inside the workspace box's z range", grasp_z_m);
  require(workspace.min_W.z() <= floor_z_m, "floor_z_m", ">= workspace.min_W.z", floor_z_m);
}

RobotCell robot_cell_preset(const std::string& name, double tool_length_m) {
  RobotCell c;
  c.tool_length_m = tool_length_m;
  if (name == "paper") {
    // The authors' flange heights, for the fingertips tool_length_m further down.
    c.grasp_z_m = -0.015 - tool_length_m;
    c.table_z_m = c.grasp_z_m - 0.013;
    c.floor_z_m = c.grasp_z_m - 0.005;
    c.lift_p_WE = Eigen::Vector3d(0.6, 0.2, 0.5 - tool_length_m);
    c.workspace.min_W.z() = c.table_z_m - 0.02;
  } else if (name != "clearbag") {
    throw ConfigError("RobotCell preset \"" + name + "\": expected " + kRobotCellPresets);
  }
  c.validate();
  return c;
}

void apply_cell(const RobotCell& cell, ExecutorConfig& executor) {
  cell.validate();
  executor.controller.floor_z_m = cell.floor_z_m;
  executor.lift_position_m = cell.lift_p_WE;
  executor.workspace = cell.workspace;
}

}  // namespace clearbag::control

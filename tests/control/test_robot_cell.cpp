#include <gtest/gtest.h>

#include <limits>
#include <map>

#include "clearbag/control/control_config_json.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/core/errors.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
// Flange position p_WH of the true arm at the moment each phase begins.
struct FlangeAtPhases {
  std::map<ExecutorPhase, Eigen::Vector3d> p_WH_at_end;  // the last cycle of each phase
};

FlangeAtPhases run_paper_sequence(const RobotCell& cell) {
  const ArmModel model(sawyer_description(cell.tool_length_m));
  ExecutorConfig c;
  apply_cell(cell, c);
  c.move_duration_s = 4.0;
  c.hold_s = 0.5;
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot robot(model, model.q_neutral, rc);
  GraspExecutor ex(model, c);
  GraspPose g;
  g.p_WG << 0.545, 0.086, cell.grasp_z_m;  // the camera model maps onto the cell's grasp plane
  g.theta_rad = 0.7;
  FlangeAtPhases out;
  KinematicsWorkspace ws(model);
  const ExecutionResult r =
      run_grasp(robot, ex, g, 120.0, [&](const ExecutorCommand& cmd, const JointState&) {
        forward_kinematics(model, robot.q_true(), ws);
        out.p_WH_at_end[cmd.phase] = ws.X_WH.translation();
      });
  EXPECT_TRUE(r.success) << r.abort_reason;
  return out;
}
}  // namespace

TEST(RobotCell, PaperPresetPutsTheFlangeWhereTheAuthorsFlangeWent) {
  for (const double tool_m : {0.10, 0.15}) {
    const RobotCell cell = robot_cell_preset("paper", tool_m);
    const FlangeAtPhases f = run_paper_sequence(cell);
    // Fingers close with the flange at the authors' grasp height z = -0.015 m ...
    ASSERT_TRUE(f.p_WH_at_end.count(ExecutorPhase::kClose));
    EXPECT_NEAR(f.p_WH_at_end.at(ExecutorPhase::kClose).z(), -0.015, 0.002) << "tool " << tool_m;
    // ... and the lift ends with the flange at (0.6, 0.2, 0.5) m.
    ASSERT_TRUE(f.p_WH_at_end.count(ExecutorPhase::kHold));
    EXPECT_LT((f.p_WH_at_end.at(ExecutorPhase::kHold) - Eigen::Vector3d(0.6, 0.2, 0.5)).norm(),
              0.003)
        << "tool " << tool_m;
  }
}

TEST(RobotCell, ClearbagPresetPutsTheFingertipsOnThePaperPlane) {
  const RobotCell cell = robot_cell_preset("clearbag");
  EXPECT_EQ(cell.grasp_z_m, -0.015);
  const FlangeAtPhases f = run_paper_sequence(cell);
  EXPECT_NEAR(f.p_WH_at_end.at(ExecutorPhase::kClose).z(), -0.015 + cell.tool_length_m, 0.002);
}

TEST(RobotCell, DefaultsAreTheClearbagPresetAndFeedTheControllerFloor) {
  const RobotCell d;
  const RobotCell p = robot_cell_preset("clearbag");
  EXPECT_EQ(d.floor_z_m, p.floor_z_m);
  EXPECT_EQ(d.table_z_m, p.table_z_m);
  EXPECT_EQ(ControllerConfig{}.floor_z_m, d.floor_z_m);
  EXPECT_EQ(ExecutorConfig{}.lift_position_m, d.lift_p_WE);
  ExecutorConfig e;
  RobotCell low = robot_cell_preset("paper");
  apply_cell(low, e);
  EXPECT_EQ(e.controller.floor_z_m, low.floor_z_m);
  EXPECT_EQ(e.lift_position_m, low.lift_p_WE);
  EXPECT_EQ(e.workspace.min_W, low.workspace.min_W);
}

TEST(RobotCell, ValidateNamesTheBadField) {
  auto expect_field = [](RobotCell c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  RobotCell c;
  c.tool_length_m = 0.6;
  expect_field(c, "tool_length_m");
  c = RobotCell{};
  c.floor_z_m = c.grasp_z_m + 0.01;  // the grasp would be below the floor
  expect_field(c, "floor_z_m");
  c = RobotCell{};
  c.grasp_z_m = c.table_z_m - 0.01;
  expect_field(c, "grasp_z_m");
  c = RobotCell{};
  c.lift_p_WE.z() = 2.0;
  expect_field(c, "lift_p_WE");
  c = RobotCell{};
  c.workspace.min_W.x() = c.workspace.max_W.x();
  expect_field(c, "workspace.min_W.x");
  c = RobotCell{};
  c.table_z_m = std::numeric_limits<double>::quiet_NaN();
  expect_field(c, "table_z_m");
  EXPECT_THROW(robot_cell_preset("lab"), ConfigError);
}

TEST(RobotCell, JsonRoundTripsAndAPresetIsOneField) {
  const RobotCell paper = robot_cell_preset("paper", 0.12);
  const RobotCell back = robot_cell_from_json(to_json(paper));
  EXPECT_EQ(back.grasp_z_m, paper.grasp_z_m);
  EXPECT_EQ(back.lift_p_WE, paper.lift_p_WE);
  EXPECT_EQ(back.workspace.min_W, paper.workspace.min_W);
  const RobotCell p2 = robot_cell_from_json({{"preset", "paper"}, {"tool_length_m", 0.12}});
  EXPECT_EQ(p2.grasp_z_m, paper.grasp_z_m);
  const RobotCell t = robot_cell_from_json({{"table_z_m", -0.03}});
  EXPECT_EQ(t.table_z_m, -0.03);
  EXPECT_THROW(robot_cell_from_json({{"table_height", -0.03}}), InputError);
  EXPECT_THROW(robot_cell_from_json({{"preset", "lab"}}), ConfigError);
  // In a ControlConfig the cell sets the executor's derived fields; explicit ones win.
  const ControlConfig cc = control_config_from_json({{"cell", {{"preset", "paper"}}}});
  EXPECT_EQ(cc.executor.lift_position_m, robot_cell_preset("paper").lift_p_WE);
  const ControlConfig cc2 = control_config_from_json(
      {{"cell", {{"preset", "paper"}}}, {"executor", {{"lift_position_m", {0.5, 0.1, 0.3}}}}});
  EXPECT_EQ(cc2.executor.lift_position_m, Eigen::Vector3d(0.5, 0.1, 0.3));
}

TEST(GraspExecutor, RefusesAGraspOutsideTheWorkspaceBox) {
  const ArmModel model(sawyer_description());
  ExecutorConfig c;
  apply_cell(RobotCell{}, c);
  KinematicRobot robot(model, model.q_neutral);
  GraspExecutor ex(model, c);
  GraspPose g;
  g.p_WG << 0.545, c.workspace.max_W.y() + 0.05, -0.015;
  g.theta_rad = 0.0;
  const ExecutionResult r = run_grasp(robot, ex, g, 5.0);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.abort_reason.find("workspace box"), std::string::npos) << r.abort_reason;
  EXPECT_LE(r.cycles, 2);
}

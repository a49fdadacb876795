// The hover check on the Sawyer stand-in (clearbag_sim_node, kinematic world):
// clearbag_control_node with behaviour hover moves the fingertips above a table point through the
// command guard, or refuses a target outside the workspace before moving.

#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/robot_description.hpp"
#include "control_watch.hpp"
#include "ros_graph.hpp"

namespace rt = clearbag::rostest;

namespace {
using Watch = rt::ControlWatch;

std::vector<std::string> hover_args(const std::string& p_W_table) {
  return {"_behaviour:=hover",
          "_hover/p_W_table:=" + p_W_table,
          "_hover/max_linear_speed_m_s:=0.1",
          "_hover/max_angular_speed_rad_s:=0.5",
          "_hover/settle_s:=8.0",
          "_robot/guard/joint_state_timeout_s:=0.5",
          "_exit_when_stopped:=false"};
}
}  // namespace

TEST(HoverNode, FingertipsEndFiveCentimetresAboveTheTablePointThroughTheStandIn) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Watch w(graph->nh());
  rt::Child& sim = graph->start_node("clearbag_sim_node", {"_camera_rate_hz:=1"});
  rt::Child& control =
      graph->start_node("clearbag_control_node", hover_args("[0.545, 0.086, -0.028]"));
  ASSERT_TRUE(w.connected(30.0)) << control.log_tail();
  ASSERT_TRUE(w.send_start(15.0)) << control.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return w.last().finished; }, 60.0)) << control.log_tail();
  const auto st = w.last();
  ASSERT_EQ(st.phase, "reached") << st.abort_message << "\n" << control.log_tail();
  EXPECT_NE(st.abort_message.find("offset"), std::string::npos) << st.abort_message;
  // Where the stand-in's arm is, by the kinematics of its reported angles.
  const clearbag::RobotDescription sawyer = clearbag::sawyer_description();
  const clearbag::control::ArmModel arm(sawyer);
  const Eigen::Isometry3d X_WE =
      clearbag::control::tool_pose(arm, w.with([](Watch& x) { return x.states.back().q; }));
  EXPECT_LT((X_WE.translation() - Eigen::Vector3d(0.545, 0.086, 0.022)).norm(), 2e-3)
      << X_WE.translation().transpose();
  EXPECT_LT((X_WE.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.02);  // pointing down
  w.with([&](Watch& x) {
    for (const auto& c : x.commands)
      for (int k = 0; k < 7; ++k)
        EXPECT_LE(std::abs(c.v[k]), 0.3 * arm.velocity_limit_rad_s[k] + 1e-9);
  });
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(sim.stop(), 0);
}

TEST(HoverNode, ATargetOutsideTheWorkspaceIsRefusedWithoutMoving) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Watch w(graph->nh());
  rt::Child& sim = graph->start_node("clearbag_sim_node", {"_camera_rate_hz:=1"});
  rt::Child& control = graph->start_node("clearbag_control_node", hover_args("[1.5, 0.1, -0.028]"));
  ASSERT_TRUE(w.connected(30.0)) << control.log_tail();
  ASSERT_TRUE(w.send_start(15.0)) << control.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return w.last().finished; }, 30.0)) << control.log_tail();
  const auto st = w.last();
  EXPECT_EQ(st.phase, "refused");
  EXPECT_NE(st.abort_message.find("outside the workspace"), std::string::npos) << st.abort_message;
  w.with([](Watch& x) {
    for (const auto& c : x.commands) EXPECT_TRUE(c.v.isZero(0.0)) << "a command moved the arm";
  });
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(sim.stop(), 0);
}

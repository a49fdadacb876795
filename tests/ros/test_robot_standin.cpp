// The Sawyer stand-in (clearbag_sim_node, kinematic world) with the real robot's semantics:
// /robot/state with enable and E-stop, the command timeout it takes from the controller, and
// Intera's electric gripper on the IO topics with its calibrate/ready cycle. The whole graph runs:
// sim node, vision node, control node with the grasp behaviour.
#include <std_msgs/Bool.h>

#include <algorithm>

#include "clearbag/core/robot_description.hpp"
#include "control_watch.hpp"
#include "ros_graph.hpp"

namespace rt = clearbag::rostest;

namespace {
using Watch = rt::ControlWatch;

// The grasp loop, fast: short moves, a small de-noiser window; nothing held is no abort (the
// stand-in has no bag), so the executor reaches the lift.
std::vector<std::string> control_args(bool intera_gripper) {
  std::vector<std::string> a{"_behaviour:=grasp",
                             "_robot/guard/joint_state_timeout_s:=0.5",
                             "_robot/guard/velocity_scale:=1.0",
                             "_denoiser/early_min_count:=5",
                             "_executor/move_duration_s:=1.0",
                             "_executor/descend_duration_s:=1.0",
                             "_executor/lift_duration_s:=4.0",
                             "_executor/hold_s:=0.5",
                             "_executor/max_linear_speed_m_s:=0.5",
                             "_executor/abort_if_nothing_held:=false",
                             "_exit_when_stopped:=false"};
  if (intera_gripper) a.push_back("_robot/gripper:=intera");
  return a;
}
}  // namespace

TEST(SawyerStandIn, AnUncalibratedGripperIsCalibratedBeforeTheFirstGraspEvenWhenACalibrateIsLost) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Watch w(graph->nh());
  rt::Child& sim = graph->start_node("clearbag_sim_node",
                                     {"_width_px:=640", "_height_px:=360", "_camera_rate_hz:=15",
                                      "_robot/gripper:=intera", "_gripper_lost_calibrations:=1"});
  rt::Child& vision = graph->start_node("clearbag_vision_node",
                                        {"_planner:=classical", "_camera_model/model:=pinhole"});
  rt::Child& control = graph->start_node("clearbag_control_node", control_args(true));
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return w.start.getNumSubscribers() > 0 &&
               w.with([](Watch& x) { return !x.states.empty(); });
      },
      30.0))
      << control.log_tail();
  ASSERT_TRUE(w.send_start(30.0)) << "start never accepted (the gripper should become ready)\n"
                                  << control.log_tail() << sim.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return w.saw_phase("close"); }, 40.0)) << control.log_tail();
  const auto signals = w.with([](Watch& x) { return x.gripper_signals; });
  std::string seen;
  for (const auto& s : signals) seen += s + " ";
  ASSERT_FALSE(signals.empty());
  EXPECT_EQ(signals.front(), "calibrate") << seen;
  // The stand-in drops the first calibrate (as a command published before the gripper's
  // subscriber connected is dropped): the node sends it again, every one before the first
  // position command, and a bounded number of times.
  const auto first_position = std::find(signals.begin(), signals.end(), "position_m");
  EXPECT_NE(first_position, signals.end()) << seen;
  EXPECT_EQ(std::find(first_position, signals.end(), "calibrate"), signals.end()) << seen;
  EXPECT_NE(std::find(signals.begin(), signals.end(), "holding_force_n"), signals.end()) << seen;
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(vision.stop(), 0);
  EXPECT_EQ(sim.stop(), 0);
  // How many the node sent, from its own log once it has exited: the watcher here, like the
  // stand-in, may connect after the node's first calibrate (the node sends once the gripper topic
  // has any subscriber).
  const std::string control_log = control.log_tail(std::size_t(1) << 24);
  std::ptrdiff_t calibrates = 0;
  for (std::size_t at = 0;
       (at = control_log.find("is_calibrated false: calibrating", at)) != std::string::npos; ++at)
    ++calibrates;
  EXPECT_GE(calibrates, 2) << seen << "\n" << control_log;
  EXPECT_LE(calibrates, 3) << seen;
  // The stand-in counts position commands that came before its calibration finished.
  EXPECT_NE(sim.log_tail().find("0 position commands before calibration"), std::string::npos)
      << sim.log_tail();
}

TEST(SawyerStandIn, AnEstopDuringTheLiftStopsAllMotionWithin0_1sAndNothingMovesUntilANewStart) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Watch w(graph->nh());
  rt::Child& sim = graph->start_node("clearbag_sim_node",
                                     {"_width_px:=640", "_height_px:=360", "_camera_rate_hz:=15"});
  rt::Child& vision = graph->start_node("clearbag_vision_node",
                                        {"_planner:=classical", "_camera_model/model:=pinhole"});
  rt::Child& control = graph->start_node("clearbag_control_node", control_args(false));
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return w.start.getNumSubscribers() > 0 && w.estop.getNumSubscribers() > 0 &&
               w.with([](Watch& x) { return !x.states.empty(); });
      },
      30.0))
      << control.log_tail();
  ASSERT_TRUE(w.send_start(10.0)) << control.log_tail();
  ASSERT_TRUE(rt::wait_until(
      [&] { return w.with([](Watch& x) { return x.status.phase == "lift"; }); }, 40.0))
      << w.with([](Watch& x) { return x.status.phase; }) << "\n"
      << control.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // well into the lift
  ASSERT_GT(w.with([](Watch& x) { return x.commands.back().v.norm(); }), 0.01)
      << "not moving in the lift";
  std_msgs::Bool press;
  press.data = true;
  const double t_estop = rt::now_s();
  w.estop.publish(press);
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return w.with(
            [](Watch& x) { return x.status.stop_reason == "stopped_robot_state: estop"; });
      },
      2.0))
      << control.log_tail();
  // The controller's commands: zero within 0.1 s of the E-stop, and zero from then on.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto cmds = w.with([](Watch& x) { return x.commands; });
  double t_zero = -1;
  for (const auto& c : cmds) {
    if (c.t_s <= t_estop) continue;
    if (t_zero < 0 && c.v.isZero(0.0)) t_zero = c.t_s;
    if (t_zero >= 0) EXPECT_TRUE(c.v.isZero(0.0)) << "a command moved after the E-stop";
  }
  ASSERT_GE(t_zero, 0.0);
  std::printf("[ measured ] E-stop during the lift -> zero command %.1f ms\n",
              1e3 * (t_zero - t_estop));
  EXPECT_LT(t_zero - t_estop, 0.1);
  // Release, re-enable: the arm may move again, but nothing starts it.
  press.data = false;
  w.estop.publish(press);
  std_msgs::Bool on;
  on.data = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  w.enable.publish(on);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::size_t n_states = w.with([](Watch& x) { return x.states.size(); });
  const std::size_t n_cmds = w.with([](Watch& x) { return x.commands.size(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  w.with([&](Watch& x) {
    ASSERT_GT(x.states.size(), n_states + 50) << "the stand-in stopped reporting";
    for (std::size_t i = n_states; i < x.states.size(); ++i)
      EXPECT_LT((x.states[i].q - x.states[n_states].q).cwiseAbs().maxCoeff(), 1e-12)
          << "the arm moved without a start";
    for (std::size_t i = n_cmds; i < x.commands.size(); ++i)
      EXPECT_TRUE(x.commands[i].v.isZero(0.0));
  });
  EXPECT_EQ(w.with([](Watch& x) { return x.status.state; }), "waiting_for_start")
      << control.log_tail();
  EXPECT_TRUE(control.running());
  // A new start begins from a fresh perception: homing/perceiving again, never the old lift.
  w.with([](Watch& x) { x.phases.clear(); });
  ASSERT_TRUE(w.send_start(10.0)) << control.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto phase = w.with([](Watch& x) { return x.status.phase; });
  EXPECT_TRUE(phase == "homing" || phase == "perceiving") << phase;
  EXPECT_FALSE(w.with([](Watch& x) { return x.status.decided; })) << "the old decision was kept";
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(vision.stop(), 0);
  EXPECT_EQ(sim.stop(), 0);
}

// clearbag_control_node against a real master: this test process plays the Sawyer (joint states
// in, JointCommand out) and the operator (start signal, SIGINT).
#include <clearbag_msgs/ControlStatus.h>
#include <clearbag_msgs/GraspProposalArray.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Float64.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <mutex>
#include <random>

#include "clearbag/control/pd_controller.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/conversions.hpp"
#include "ros_graph.hpp"

namespace cr = clearbag::ros;
namespace rt = clearbag::rostest;
using clearbag::JointVector;

namespace {

struct Received {
  double t_s;  // steady receive time
  intera_core_msgs::JointCommand msg;
};

// The robot side of the graph: publishes joint states, records commands and status.
class FakeSawyer {
 public:
  explicit FakeSawyer(::ros::NodeHandle& nh) {
    js_pub_ = nh.advertise<sensor_msgs::JointState>("/robot/joint_states", 10);
    // As Sawyer: /robot/state, latched here, says enabled (the node refuses to start otherwise).
    robot_state_pub_ = nh.advertise<intera_core_msgs::RobotAssemblyState>("/robot/state", 1, true);
    intera_core_msgs::RobotAssemblyState st;
    st.enabled = st.ready = st.homed = true;
    robot_state_pub_.publish(st);
    start_pub_ = nh.advertise<std_msgs::Empty>("/clearbag/start", 1);
    proposals_pub_ = nh.advertise<clearbag_msgs::GraspProposalArray>("/clearbag/proposals", 10);
    cmd_sub_ = nh.subscribe<intera_core_msgs::JointCommand>(
        "/robot/limb/right/joint_command", 100,
        boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
            [this](const intera_core_msgs::JointCommandConstPtr& m) {
              std::lock_guard<std::mutex> lock(mutex_);
              commands_.push_back({rt::now_s(), *m});
            }),
        ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay());
    status_sub_ = nh.subscribe<clearbag_msgs::ControlStatus>(
        "/clearbag/control_status", 10,
        boost::function<void(const clearbag_msgs::ControlStatusConstPtr&)>(
            [this](const clearbag_msgs::ControlStatusConstPtr& m) {
              std::lock_guard<std::mutex> lock(mutex_);
              status_ = *m;
            }));
  }
  // Waits until the control node is connected to all our topics.
  bool connected(double timeout_s) {
    return rt::wait_until(
        [&] {
          return js_pub_.getNumSubscribers() > 0 && start_pub_.getNumSubscribers() > 0 &&
                 robot_state_pub_.getNumSubscribers() > 0 &&
                 proposals_pub_.getNumSubscribers() > 0 && cmd_sub_.getNumPublishers() > 0;
        },
        timeout_s);
  }
  void publish_state(const JointVector& q) {
    clearbag::JointState s;
    s.q_rad = q;
    s.stamp_s = ::ros::Time::now().toSec();
    js_pub_.publish(cr::joint_state_to_message(s));
    last_state_s_ = rt::now_s();
  }
  void publish_raw(const sensor_msgs::JointState& m) { js_pub_.publish(m); }
  // /robot/state as Sawyer reports an E-stop (stopped, button pressed, motors disabled), its
  // release (stopped cleared, still disabled) and a re-enable.
  void publish_robot_state(bool enabled, bool stopped) {
    intera_core_msgs::RobotAssemblyState st;
    st.enabled = st.ready = enabled;
    st.homed = true;
    st.stopped = stopped;
    st.estop_button = stopped ? intera_core_msgs::RobotAssemblyState::ESTOP_BUTTON_PRESSED
                              : intera_core_msgs::RobotAssemblyState::ESTOP_BUTTON_UNPRESSED;
    st.estop_source = stopped ? intera_core_msgs::RobotAssemblyState::ESTOP_SOURCE_USER
                              : intera_core_msgs::RobotAssemblyState::ESTOP_SOURCE_NONE;
    robot_state_pub_.publish(st);
  }
  // A message sent right after a connection comes up can be lost in ROS 1: send start a few times
  // (a start while running is ignored by the node).
  void start() {
    for (int i = 0; i < 3; ++i) {
      start_pub_.publish(std_msgs::Empty());
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  }
  void publish_proposals(const clearbag_msgs::GraspProposalArray& m) { proposals_pub_.publish(m); }
  std::vector<Received> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::size_t n_commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }
  clearbag_msgs::ControlStatus status() {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  double last_state_s() const { return last_state_s_; }

 private:
  ::ros::Publisher js_pub_, start_pub_, proposals_pub_, robot_state_pub_;
  ::ros::Subscriber cmd_sub_, status_sub_;
  std::mutex mutex_;
  std::vector<Received> commands_;
  clearbag_msgs::ControlStatus status_;
  std::atomic<double> last_state_s_{0.0};
};

JointVector velocity_of(const intera_core_msgs::JointCommand& m) {
  auto v = cr::velocity_from_command(m);
  return v ? *v : JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
}

const clearbag::RobotDescription& sawyer() {
  static const auto d = clearbag::sawyer_description();
  return d;
}

// q_neutral with j0 and j3 offset, so the home behaviour commands a non-zero velocity.
JointVector offset_pose() {
  JointVector q = sawyer().q_neutral;
  q[0] += 0.3;
  q[3] -= 0.2;
  return q;
}

}  // namespace

TEST(ControlNode, WaitsForStartThenPublishesAtItsRateWithin5Percent) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  rt::Child& node =
      graph->start_node("clearbag_control_node", {"_behaviour:=home", "_robot/rate_hz:=100"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  rt::Ticker states(100.0, [&] { robot.publish_state(offset_pose()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(robot.n_commands(), 0u) << "the node moved before the start signal";
  EXPECT_EQ(robot.status().state, "waiting_for_start");
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 0; }, 5.0)) << node.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const auto cmds = robot.commands();
  // Rate over the last 2 s of receive times (the first messages may queue behind connection setup).
  std::vector<double> t;
  for (const auto& c : cmds) t.push_back(c.t_s);
  const double t_end = t.back(), t_begin = t_end - 2.0;
  const auto first = std::lower_bound(t.begin(), t.end(), t_begin);
  const double n_intervals = static_cast<double>(std::distance(first, t.end()) - 1);
  const double rate_hz = n_intervals / (t_end - *first);
  std::vector<double> gaps_ms;
  for (auto it = first + 1; it != t.end(); ++it) gaps_ms.push_back(1e3 * (*it - *(it - 1)));
  std::printf(
      "[ measured ] control node JointCommand rate %.2f Hz (target 100), gap p50 %.2f ms, "
      "p99 %.2f ms, max %.2f ms over %zu gaps\n",
      rate_hz, rt::percentile(gaps_ms, 0.5), rt::percentile(gaps_ms, 0.99),
      rt::percentile(gaps_ms, 1.0), gaps_ms.size());
  EXPECT_NEAR(rate_hz, 100.0, 5.0);
  // The robot's command timeout is 0.2 s: no gap may come close to it.
  EXPECT_LT(rt::percentile(gaps_ms, 1.0), 150.0);
  for (const auto& c : cmds) {
    ASSERT_EQ(c.msg.mode, intera_core_msgs::JointCommand::VELOCITY_MODE);
    ASSERT_EQ(c.msg.names.size(), 7u);
  }
  // Home behaviour: moving j0 back toward neutral (negative), j3 positive.
  const JointVector v = velocity_of(cmds.back().msg);
  EXPECT_LT(v[0], 0.0);
  EXPECT_GT(v[3], 0.0);
  states.stop();
  node.stop();
}

TEST(ControlNode, RunsOnSimulatedTimeFromClockAndWaitsWhileTheClockStands) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  // Nodes started from now on use /clock (this test process keeps wall time).
  graph->nh().setParam("/use_sim_time", true);
  struct ResetSimTime {
    ~ResetSimTime() { ::ros::param::del("/use_sim_time"); }
  } reset;
  FakeSawyer robot(graph->nh());
  ::ros::Publisher clock_pub = graph->nh().advertise<rosgraph_msgs::Clock>("/clock", 10);
  rt::Child& node =
      graph->start_node("clearbag_control_node", {"_behaviour:=home", "_robot/rate_hz:=100"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  // A simulation at half real time: every 10 ms of wall time the clock advances 5 ms, and the
  // robot reports its state; while paused, neither happens.
  std::atomic<bool> paused{false};
  std::atomic<std::int64_t> sim_us{1000000};
  rt::Ticker sim(100.0, [&] {
    if (paused) return;
    sim_us += 5000;
    rosgraph_msgs::Clock c;
    c.clock.fromNSec(static_cast<std::uint64_t>(sim_us.load()) * 1000);
    clock_pub.publish(c);
    robot.publish_state(offset_pose());
  });
  ASSERT_TRUE(rt::wait_until([&] { return clock_pub.getNumSubscribers() > 0; }, 10.0))
      << node.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 0; }, 10.0)) << node.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  auto cmds = robot.commands();
  ASSERT_GT(cmds.size(), 20u);
  // Over the second half: commands per second of simulated time (their stamps) and of wall time.
  const std::size_t i0 = cmds.size() / 2, i1 = cmds.size() - 1;
  const double n = static_cast<double>(i1 - i0);
  const double rate_sim_hz =
      n / (cmds[i1].msg.header.stamp.toSec() - cmds[i0].msg.header.stamp.toSec());
  const double rate_wall_hz = n / (cmds[i1].t_s - cmds[i0].t_s);
  const double clock_wall_ratio = 0.005 / 0.010;
  std::printf(
      "[ measured ] control node on /clock at %.2fx real time: %.1f commands per simulated s, %.1f "
      "per wall s\n",
      clock_wall_ratio, rate_sim_hz, rate_wall_hz);
  EXPECT_NEAR(rate_sim_hz, 100.0, 10.0);
  EXPECT_LT(rate_wall_hz, 80.0) << "the node ran on wall time";
  // The clock stands for 1 s of wall time (ten times the joint-state timeout): no safe stop and
  // no commands; then the simulation resumes and so do the commands.
  paused = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  const std::size_t n_paused = robot.n_commands();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_LE(robot.n_commands(), n_paused + 1);
  EXPECT_EQ(robot.status().state, "running") << node.log_tail();
  EXPECT_EQ(robot.status().stop_reason, "");
  paused = false;
  EXPECT_TRUE(rt::wait_until([&] { return robot.n_commands() > n_paused + 10; }, 5.0))
      << node.log_tail();
  sim.stop();
  node.stop();
}

TEST(ControlNode, StopsTheArmWithin0_2sWhenJointStatesStop) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  rt::Child& node = graph->start_node("clearbag_control_node", {"_behaviour:=home"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  auto states = std::make_unique<rt::Ticker>(100.0, [&] { robot.publish_state(offset_pose()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 50; }, 5.0)) << node.log_tail();
  states.reset();  // joint states stop
  const double t_last_state = robot.last_state_s();
  // The node stops by itself (exit_when_stopped) after holding zero for stop_hold_s.
  const auto status = node.wait_exit(5.0);
  ASSERT_TRUE(status) << "node still running after the joint states stopped\n" << node.log_tail();
  EXPECT_EQ(*status, 0) << node.log_tail();
  const auto cmds = robot.commands();
  ASSERT_FALSE(cmds.empty());
  EXPECT_GT(velocity_of(cmds[cmds.size() / 4].msg).norm(), 0.01);  // it was moving
  double t_first_zero = -1;
  for (const auto& c : cmds) {
    const JointVector v = velocity_of(c.msg);
    ASSERT_TRUE(v.allFinite());
    if (c.t_s > t_last_state && v.isZero(0.0) && t_first_zero < 0) t_first_zero = c.t_s;
    if (t_first_zero >= 0) EXPECT_TRUE(v.isZero(0.0)) << "moved again after the stop";
  }
  ASSERT_GE(t_first_zero, 0.0) << "no zero-velocity command after the joint states stopped";
  const double stop_latency_s = t_first_zero - t_last_state;
  const double quiet_after_s = cmds.back().t_s - t_last_state;
  std::printf(
      "[ measured ] last joint state -> first zero command %.1f ms; last command %.1f ms after\n",
      1e3 * stop_latency_s, 1e3 * quiet_after_s);
  EXPECT_LT(stop_latency_s, 0.2);
  EXPECT_EQ(robot.status().stop_reason, "stopped_stale_joint_state");
  EXPECT_LT(quiet_after_s, 0.5) << "the node must go quiet after its zero-velocity hold";
}

TEST(ControlNode, NeverPublishesNanOrOverLimitForAdversarialStatesAndProposals) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  rt::Child& node = graph->start_node("clearbag_control_node",
                                      {"_behaviour:=home", "_home_gain_1_s:=50.0",
                                       // the full limits: the test drives the node to them
                                       "_robot/guard/velocity_scale:=1.0", "_home_speed_ratio:=1.0",
                                       // this test is about values, not staleness
                                       "_robot/guard/joint_state_timeout_s:=0.5"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  std::atomic<int> tick{0};
  auto states = std::make_unique<rt::Ticker>(200.0, [&] {
    const int k = tick++;
    JointVector q = sawyer().q_neutral;
    for (int j = 0; j < 7; ++j)  // big jumps (the gain asks for far too much), inside the limits
      q[j] = std::clamp(q[j] + u(rng), sawyer().lower_limits()[j] + 0.05,
                        sawyer().upper_limits()[j] - 0.05);
    clearbag::JointState s;
    s.q_rad = q;
    auto m = cr::joint_state_to_message(s);
    m.header.stamp = ::ros::Time::now();
    switch (k % 6) {
      case 1:
        m.position[k % 7] = nan;
        break;
      case 2:
        m.velocity[k % 7] = inf;
        break;
      case 3:
        m.name[k % 7] = "right_j9";
        break;
      case 4:
        m.position.resize(3);
        break;
      default:
        break;  // valid
    }
    robot.publish_raw(m);
    if (k % 7 == 0) {
      clearbag_msgs::GraspProposalArray p;
      p.header.stamp = ::ros::Time::now();
      p.header.frame_id = "base";
      clearbag_msgs::GraspProposal g;
      g.has_pose = true;
      g.p_WG.x = (k % 2) ? nan : 1e300;
      g.p_WG.y = -inf;
      g.theta_rad = nan;
      g.u_px = nan;
      p.proposals = {g, g};
      robot.publish_proposals(p);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 0; }, 5.0)) << node.log_tail();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_TRUE(node.running()) << "node died under adversarial input\n" << node.log_tail();
  states.reset();
  // Finally a joint far outside its limits: the node must stop.
  JointVector q_bad = sawyer().q_neutral;
  q_bad[1] = sawyer().upper_limits()[1] + 0.5;
  rt::Ticker bad(100.0, [&] { robot.publish_state(q_bad); });
  const auto status = node.wait_exit(5.0);
  bad.stop();
  ASSERT_TRUE(status) << node.log_tail();
  EXPECT_EQ(*status, 0);
  const auto cmds = robot.commands();
  const JointVector vmax = sawyer().velocity_limits();
  std::size_t saturated = 0;
  for (const auto& c : cmds) {
    ASSERT_EQ(c.msg.velocity.size(), 7u);
    const JointVector v = velocity_of(c.msg);
    ASSERT_TRUE(v.allFinite());
    for (int j = 0; j < 7; ++j) ASSERT_LE(std::abs(v[j]), vmax[j]) << "joint " << j;
    if (((v.cwiseAbs() - vmax).array() > -1e-9).any()) ++saturated;
  }
  // The status with the stop reason may arrive after the last command.
  rt::wait_until([&] { return !robot.status().stop_reason.empty(); }, 2.0);
  const auto st = robot.status();
  std::printf(
      "[ measured ] %zu commands, %zu at a velocity limit; rejected %llu joint states, %llu "
      "proposals\n",
      cmds.size(), saturated, static_cast<unsigned long long>(st.rejected_joint_states),
      static_cast<unsigned long long>(st.rejected_proposals));
  EXPECT_GT(saturated, 0u) << "the test never pushed the node to its limits";
  EXPECT_GT(st.rejected_joint_states, 0u);
  EXPECT_GT(st.rejected_proposals, 0u);
  EXPECT_EQ(st.stop_reason, "stopped_limit_violation");
  EXPECT_TRUE(velocity_of(cmds.back().msg).isZero(0.0));
}

TEST(ControlNode, SigintSendsZeroVelocityAndExits) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  rt::Child& node = graph->start_node("clearbag_control_node", {"_behaviour:=home"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  rt::Ticker states(100.0, [&] { robot.publish_state(offset_pose()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 30; }, 5.0)) << node.log_tail();
  EXPECT_EQ(node.stop(5.0), 0) << node.log_tail();  // SIGINT by PID
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto cmds = robot.commands();
  ASSERT_GT(cmds.size(), 30u);
  EXPECT_GT(velocity_of(cmds[20].msg).norm(), 0.01);  // it was moving
  EXPECT_TRUE(velocity_of(cmds.back().msg).isZero(0.0))
      << "the last command before exit must be zero";
}

// The robot's E-stop while the arm moves: zero within 0.1 s, a latch that survives the E-stop's
// release and the re-enable, and motion again only after a new start.
TEST(ControlNode, RobotEstopStopsWithin0_1sAndNothingMovesAfterReenableUntilANewStart) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  rt::Child& node = graph->start_node(
      "clearbag_control_node", {"_behaviour:=home", "_robot/guard/joint_state_timeout_s:=0.5"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  rt::Ticker states(100.0, [&] { robot.publish_state(offset_pose()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 30; }, 5.0)) << node.log_tail();
  ASSERT_GT(velocity_of(robot.commands().back().msg).norm(), 0.01) << "it was not moving";
  const double t_estop = rt::now_s();
  robot.publish_robot_state(false, true);
  ASSERT_TRUE(rt::wait_until(
      [&] { return robot.status().stop_reason == "stopped_robot_state: estop"; }, 2.0))
      << robot.status().stop_reason << "\n"
      << node.log_tail();
  auto cmds = robot.commands();
  double t_first_zero = -1;
  for (const auto& c : cmds) {
    if (c.t_s <= t_estop) continue;
    const JointVector v = velocity_of(c.msg);
    if (t_first_zero < 0 && v.isZero(0.0)) t_first_zero = c.t_s;
    if (t_first_zero >= 0) EXPECT_TRUE(v.isZero(0.0)) << "moved again after the E-stop";
  }
  ASSERT_GE(t_first_zero, 0.0) << "no zero command after the E-stop";
  std::printf("[ measured ] E-stop report -> first zero command %.1f ms\n",
              1e3 * (t_first_zero - t_estop));
  EXPECT_LT(t_first_zero - t_estop, 0.1);
  // Release and re-enable: the robot may move, but nothing starts it.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.publish_robot_state(false, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  robot.publish_robot_state(true, false);
  const std::size_t n_after_stop = robot.n_commands();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  cmds = robot.commands();
  for (std::size_t i = n_after_stop; i < cmds.size(); ++i)
    EXPECT_TRUE(velocity_of(cmds[i].msg).isZero(0.0))
        << "moved after the re-enable without a start";
  EXPECT_TRUE(node.running()) << "an E-stop is a pause, not an exit\n" << node.log_tail();
  EXPECT_EQ(robot.status().state, "waiting_for_start");
  // A new start: it moves again.
  robot.start();
  ASSERT_TRUE(rt::wait_until(
      [&] {
        const auto c = robot.commands();
        return c.size() > n_after_stop && velocity_of(c.back().msg).norm() > 0.01;
      },
      5.0))
      << node.log_tail();
  EXPECT_EQ(robot.status().state, "running");
  states.stop();
  node.stop();
}

TEST(ControlNode, StartIsRefusedWhileTheRobotIsDisabled) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  robot.publish_robot_state(false, false);  // latched: the node sees a disabled robot
  rt::Child& node = graph->start_node("clearbag_control_node", {"_behaviour:=home"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  rt::Ticker states(100.0, [&] { robot.publish_state(offset_pose()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(robot.n_commands(), 0u) << "moved while the robot reported disabled\n"
                                    << node.log_tail();
  EXPECT_EQ(robot.status().state, "waiting_for_start");
  robot.publish_robot_state(true, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  robot.start();
  EXPECT_TRUE(rt::wait_until([&] { return robot.n_commands() > 0; }, 5.0)) << node.log_tail();
  states.stop();
  node.stop();
}

TEST(ControlNode, HomingNeverExceeds0_3OfAnyJointsVelocityLimit) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  // A large gain and far from home: only the homing controller's ratio holds the speed down (the
  // guard's own scale is opened to the full limits here).
  rt::Child& node = graph->start_node(
      "clearbag_control_node",
      {"_behaviour:=home", "_home_gain_1_s:=50.0", "_robot/guard/velocity_scale:=1.0"});
  ASSERT_TRUE(robot.connected(20.0)) << node.log_tail();
  JointVector q = sawyer().q_neutral;
  q[0] += 1.0;
  q[1] += 0.4;
  q[5] -= 0.8;
  rt::Ticker states(100.0, [&] { robot.publish_state(q); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.start();
  ASSERT_TRUE(rt::wait_until([&] { return robot.n_commands() > 100; }, 5.0)) << node.log_tail();
  states.stop();
  node.stop();
  const JointVector vmax = sawyer().velocity_limits();
  // The controller's saturation (the paper's (2, 2, 2, 1, 1, 0.5, 0.5) rad/s) capped by Sawyer's.
  const JointVector saturation =
      clearbag::control::ControllerConfig{}.velocity_limit_rad_s.cwiseMin(vmax);
  double worst = 0.0, worst_of_saturation = 0.0;
  for (const auto& c : robot.commands()) {
    const JointVector v = velocity_of(c.msg);
    ASSERT_TRUE(v.allFinite());
    worst = std::max(worst, (v.cwiseAbs().array() / vmax.array()).maxCoeff());
    worst_of_saturation =
        std::max(worst_of_saturation, (v.cwiseAbs().array() / saturation.array()).maxCoeff());
  }
  std::printf(
      "[ measured ] homing: largest command %.4f of a joint's velocity limit, %.4f of the "
      "saturation\n",
      worst, worst_of_saturation);
  EXPECT_LE(worst, 0.3 + 1e-9);
  EXPECT_LE(worst_of_saturation, 0.3 + 1e-9);
  EXPECT_GT(worst_of_saturation, 0.29) << "the test never pushed the homing move to its ratio";
}

TEST(ControlNode, PublishesTheRobotsCommandTimeoutLatchedAndDryRunCommandsGoToTheShadowTopic) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeSawyer robot(graph->nh());
  std::mutex m;
  std::optional<double> timeout_s;
  std::size_t shadow = 0;
  ::ros::Subscriber timeout_sub = graph->nh().subscribe<std_msgs::Float64>(
      "/clearbag/dry_run/joint_command_timeout", 1,
      boost::function<void(const std_msgs::Float64ConstPtr&)>(
          [&](const std_msgs::Float64ConstPtr& x) {
            std::lock_guard<std::mutex> lock(m);
            timeout_s = x->data;
          }));
  ::ros::Subscriber shadow_sub = graph->nh().subscribe<intera_core_msgs::JointCommand>(
      "/clearbag/dry_run/joint_command", 100,
      boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
          [&](const intera_core_msgs::JointCommandConstPtr&) {
            std::lock_guard<std::mutex> lock(m);
            ++shadow;
          }));
  rt::Child& node = graph->start_node(
      "clearbag_control_node",
      {"_behaviour:=home", "_robot/dry_run:=true", "_robot/guard/joint_state_timeout_s:=0.5"});
  ASSERT_TRUE(rt::wait_until([&] { return shadow_sub.getNumPublishers() > 0; }, 20.0))
      << node.log_tail();
  rt::Ticker states(100.0, [&] { robot.publish_state(offset_pose()); });
  ASSERT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return timeout_s.has_value();
      },
      5.0))
      << node.log_tail();
  EXPECT_DOUBLE_EQ(*timeout_s, 0.2);
  // The node's start subscription may come up after its publishers: start until it moves.
  ASSERT_TRUE(rt::wait_until(
      [&] {
        robot.start();
        std::lock_guard<std::mutex> lock(m);
        return shadow > 0;
      },
      10.0))
      << node.log_tail();
  EXPECT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return shadow > 50;
      },
      5.0))
      << robot.status().state << " " << robot.status().stop_reason << "\n"
      << node.log_tail();
  EXPECT_EQ(robot.n_commands(), 0u) << "a dry run commanded the robot";
  states.stop();
  node.stop();
}

TEST(ControlNode, PublishesTheCommandTimeoutOnInterasTopic) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  std::mutex m;
  std::optional<double> timeout_s;
  ::ros::Subscriber sub = graph->nh().subscribe<std_msgs::Float64>(
      "/robot/limb/right/joint_command_timeout", 1,
      boost::function<void(const std_msgs::Float64ConstPtr&)>(
          [&](const std_msgs::Float64ConstPtr& x) {
            std::lock_guard<std::mutex> lock(m);
            timeout_s = x->data;
          }));
  rt::Child& node = graph->start_node("clearbag_control_node",
                                      {"_behaviour:=home", "_robot/joint_command_timeout_s:=0.15"});
  ASSERT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return timeout_s.has_value();
      },
      20.0))
      << node.log_tail();
  EXPECT_DOUBLE_EQ(*timeout_s, 0.15);
  node.stop();
}

// clearbag_msgs from Python tools: the build's genpy classes (build/ros_msgs/python) let
// `rostopic echo` decode the control node's status.
TEST(ControlNode, RostopicEchoDecodesTheControlStatusWithTheBuildsPythonClasses) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const std::string build =
      std::string(CLEARBAG_CLI).substr(0, std::string(CLEARBAG_CLI).rfind('/'));
  if (::access((build + "/ros_msgs/python/clearbag_msgs/msg/_ControlStatus.py").c_str(), R_OK) != 0)
    GTEST_SKIP() << "no genpy classes in " << build
                 << "/ros_msgs/python (python3-genpy not installed)";
  rt::Child& node = graph->start_node("clearbag_control_node", {"_behaviour:=home"});
  const std::string cmd =
      "PYTHONPATH=" + build + "/ros_msgs/python:$PYTHONPATH ROS_PACKAGE_PATH=" + build +
      "/ros_msgs/share:$ROS_PACKAGE_PATH timeout 30 /usr/bin/python3 /usr/bin/rostopic echo -n1 "
      "/clearbag/control_status 2>&1";
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("state: \"waiting_for_start\""), std::string::npos) << out;
  EXPECT_NE(out.find("behaviour: \"home\""), std::string::npos) << out;
  node.stop();
}

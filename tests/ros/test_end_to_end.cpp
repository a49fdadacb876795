// The whole graph on a real master: sim node (stand-in robot + camera), vision node, control
// node, and rosbag record, all started and stopped by PID.
#include <clearbag_msgs/ControlStatus.h>
#include <clearbag_msgs/GraspProposalArray.h>
#include <clearbag_msgs/TrialOutcome.h>
#include <intera_core_msgs/JointCommand.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/bag_camera.hpp"
#include "clearbag/ros/control_behaviour.hpp"
#include "clearbag/ros/conversions.hpp"
#include "ros_graph.hpp"
#ifdef CLEARBAG_ROS_HAVE_SIM
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/trials/sim_trial.hpp"
#include "common/reachability_script.hpp"
#endif

namespace cr = clearbag::ros;
namespace rt = clearbag::rostest;
using clearbag::JointVector;

namespace {
struct Observer {
  std::mutex mutex;
  std::optional<clearbag::JointState> state;
  std::size_t proposals = 0, proposals_with_pose = 0, commands = 0;
  bool any_bad_command = false;
  std::set<std::string> phases;
  clearbag_msgs::ControlStatus status;
  ::ros::Subscriber js, pr, cmd, st;
  ::ros::Publisher start;

  explicit Observer(::ros::NodeHandle& nh) {
    const JointVector vmax = clearbag::sawyer_description().velocity_limits();
    js = nh.subscribe<sensor_msgs::JointState>(
        "/robot/joint_states", 10,
        boost::function<void(const sensor_msgs::JointStateConstPtr&)>(
            [this](const sensor_msgs::JointStateConstPtr& m) {
              auto s = cr::joint_state_from_message(*m);
              std::lock_guard<std::mutex> lock(mutex);
              if (s) state = s;
            }));
    pr = nh.subscribe<clearbag_msgs::GraspProposalArray>(
        "/clearbag/proposals", 10,
        boost::function<void(const clearbag_msgs::GraspProposalArrayConstPtr&)>(
            [this](const clearbag_msgs::GraspProposalArrayConstPtr& m) {
              std::lock_guard<std::mutex> lock(mutex);
              ++proposals;
              if (!m->proposals.empty() && m->proposals[0].has_pose) ++proposals_with_pose;
            }));
    cmd = nh.subscribe<intera_core_msgs::JointCommand>(
        "/robot/limb/right/joint_command", 100,
        boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
            [this, vmax](const intera_core_msgs::JointCommandConstPtr& m) {
              auto v = cr::velocity_from_command(*m);
              std::lock_guard<std::mutex> lock(mutex);
              ++commands;
              if (!v || ((v->cwiseAbs() - vmax).array() > 0).any()) any_bad_command = true;
            }));
    st = nh.subscribe<clearbag_msgs::ControlStatus>(
        "/clearbag/control_status", 10,
        boost::function<void(const clearbag_msgs::ControlStatusConstPtr&)>(
            [this](const clearbag_msgs::ControlStatusConstPtr& m) {
              std::lock_guard<std::mutex> lock(mutex);
              status = *m;
              if (!m->phase.empty()) phases.insert(m->phase);
            }));
    start = nh.advertise<std_msgs::Empty>("/clearbag/start", 1);
  }
  // Publishes start until the control node reports it has left waiting_for_start (a message sent
  // right after a connection comes up can be lost in ROS 1).
  bool send_start(double timeout_s) {
    return rt::wait_until(
        [&] {
          start.publish(std_msgs::Empty());
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          std::lock_guard<std::mutex> lock(mutex);
          return !status.state.empty() && status.state != "waiting_for_start";
        },
        timeout_s);
  }
  template <class F>
  auto with(F f) {
    std::lock_guard<std::mutex> lock(mutex);
    return f(*this);
  }
};

JointVector start_pose() {
  JointVector q = clearbag::sawyer_description().q_neutral;
  q[0] += 0.25;
  q[5] -= 0.2;
  return q;
}
std::string q_param(const JointVector& q) {
  std::string s = "_initial_q_rad:=[";
  for (int j = 0; j < 7; ++j) s += (j ? "," : "") + std::to_string(q[j]);
  return s + "]";
}
}  // namespace

TEST(EndToEnd, SimVisionAndControlNodesDriveTheSimulatedArmHomeAndTheRunIsRecorded) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Observer obs(graph->nh());
  const std::string bag = graph->log_dir() + "/run.bag";
  rt::Child& recorder = graph->start_node(
      "/usr/bin/rosbag",
      {"record", "-O", bag, "/camera/color/image_raw", "/camera/aligned_depth_to_color/image_raw",
       "/camera/color/camera_info", "/robot/joint_states", "/robot/limb/right/joint_command"});
  // A smaller, slower camera than the RealSense here: this test is about the graph, not
  // throughput (test_vision_node covers 1280x720 at 30 Hz), and the machine may be busy.
  rt::Child& sim = graph->start_node(
      "clearbag_sim_node",
      {q_param(start_pose()), "_width_px:=640", "_height_px:=360", "_camera_rate_hz:=15"});
  rt::Child& vision = graph->start_node("clearbag_vision_node",
                                        {"_planner:=classical", "_camera_model/model:=pinhole"});
  // joint_state_timeout_s 0.5 s: the kinematic stand-in publishes its joint states on wall time
  // at normal priority (SCHED_FIFO is refused here), and under load it has missed the 0.1 s
  // default (a correct safe stop, but not what this test is about; ControlNode.StopsTheArm...
  // tests the 0.1 s timeout).
  rt::Child& control = graph->start_node(
      "clearbag_control_node",
      {"_behaviour:=home", "_home_gain_1_s:=2.0", "_robot/guard/joint_state_timeout_s:=0.5"});
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return obs.start.getNumSubscribers() > 0 &&
               obs.with([](Observer& o) { return o.state.has_value() && o.proposals > 0; });
      },
      30.0))
      << "sim:\n"
      << sim.log_tail() << "\nvision:\n"
      << vision.log_tail() << "\ncontrol:\n"
      << control.log_tail();
  const JointVector q0 = obs.with([](Observer& o) { return o.state->q_rad; });
  EXPECT_NEAR(q0[0], start_pose()[0], 1e-6);
  ASSERT_TRUE(obs.send_start(5.0)) << control.log_tail();
  const JointVector q_home = clearbag::sawyer_description().q_neutral;
  const bool homed = rt::wait_until(
      [&] {
        return obs.with(
            [&](Observer& o) { return (o.state->q_rad - q_home).cwiseAbs().maxCoeff() < 0.01; });
      },
      10.0);
  EXPECT_TRUE(homed) << "the arm did not reach q_neutral through the ROS graph; control status "
                     << obs.with(
                            [](Observer& o) { return o.status.state + " " + o.status.stop_reason; })
                     << "\n"
                     << control.log_tail();
  EXPECT_TRUE(obs.with([](Observer& o) { return o.proposals_with_pose > 0; })) << vision.log_tail();
  EXPECT_FALSE(obs.with([](Observer& o) { return o.any_bad_command; }));
  EXPECT_EQ(obs.with([](Observer& o) { return o.status.state; }), "running");
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(vision.stop(), 0) << vision.log_tail();
  EXPECT_EQ(recorder.stop(10.0), 0) << recorder.log_tail();
  EXPECT_EQ(sim.stop(), 0) << sim.log_tail();
  // The recording replays offline.
  ASSERT_TRUE(std::filesystem::exists(bag)) << recorder.log_tail();
  clearbag::ros::CameraModelConfig no_model;
  no_model.model = "none";
  cr::BagCamera camera(bag, {}, no_model);
  int frames = 0;
  while (camera.next_frame()) ++frames;
  std::printf(
      "[ measured ] recorded %llu colour, %llu depth messages: %d synchronised frames (%llu "
      "unsynced) in %s\n",
      static_cast<unsigned long long>(camera.stats().color_messages),
      static_cast<unsigned long long>(camera.stats().depth_messages), frames,
      static_cast<unsigned long long>(camera.stats().unsynced), bag.c_str());
  EXPECT_GE(frames, 3);  // rosbag record drops frames when the machine is busy
}

TEST(EndToEnd, GraspBehaviourRunsTheExecutorOnDenoisedProposalsFromTheVisionNode) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  Observer obs(graph->nh());
  rt::Child& sim = graph->start_node("clearbag_sim_node",
                                     {"_width_px:=640", "_height_px:=360", "_camera_rate_hz:=15"});
  rt::Child& vision = graph->start_node("clearbag_vision_node",
                                        {"_planner:=classical", "_camera_model/model:=pinhole"});
  rt::Child& control = graph->start_node(
      "clearbag_control_node",
      {"_behaviour:=grasp", "_robot/guard/joint_state_timeout_s:=0.5",  // see the test above
       "_robot/guard/velocity_scale:=1.0",                              // the paper's speeds
       "_denoiser/early_min_count:=5", "_executor/move_duration_s:=1.0",
       "_executor/descend_duration_s:=1.0", "_executor/lift_duration_s:=1.0",
       "_executor/hold_s:=0.5", "_executor/max_linear_speed_m_s:=0.5",
       "_executor/max_angular_speed_rad_s:=0.45"});  // j6 saturates at 0.5
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return obs.start.getNumSubscribers() > 0 &&
               obs.with([](Observer& o) { return o.state.has_value() && o.proposals > 0; });
      },
      30.0))
      << vision.log_tail() << control.log_tail();
  ASSERT_TRUE(obs.send_start(5.0)) << control.log_tail();
  // The stand-in has no bag physics: the fingers close on nothing, so the executor must get as
  // far as closing and then abort (or, if it does not judge holding, finish).
  const bool finished = rt::wait_until(
      [&] {
        return !control.running() || obs.with([](Observer& o) {
          return o.phases.count("aborted") > 0 || o.phases.count("done") > 0;
        });
      },
      40.0);
  const auto phases = obs.with([](Observer& o) { return o.phases; });
  std::string seen;
  for (const auto& p : phases) seen += p + " ";
  EXPECT_TRUE(finished && (phases.count("aborted") || phases.count("done")))
      << "phases seen: " << seen << "; control "
      << obs.with([](Observer& o) { return o.status.state + " " + o.status.stop_reason; }) << "\n"
      << control.log_tail() << "\nsim:\n"
      << sim.log_tail();
  std::printf("[ measured ] grasp behaviour phases seen: %s\n", seen.c_str());
  EXPECT_TRUE(phases.count("perceiving")) << seen;
  EXPECT_TRUE(phases.count("pre_grasp")) << seen;
  EXPECT_TRUE(phases.count("descend")) << seen;
  EXPECT_TRUE(phases.count("close")) << seen;
  EXPECT_FALSE(obs.with([](Observer& o) { return o.any_bad_command; }));
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(vision.stop(), 0);
  EXPECT_EQ(sim.stop(), 0);
}

// The MuJoCo sim node's world comes from the `sim` section of the system configuration file its
// parameter `config` names; a bad file stops the node before any settling, naming what is wrong.
TEST(EndToEnd, MujocoSimNodeRefusesABadConfigFileNamingTheFieldOrTheFile) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const std::string path = graph->log_dir() + "/bad_look.json";
  std::ofstream(path) << R"({"sim": {"look": {"fold_shade": 5}}})";
  rt::Child& sim = graph->start_node("clearbag_sim_node", {"_world:=mujoco", "_config:=" + path});
  const auto rc = sim.wait_exit(20.0);
  ASSERT_TRUE(rc.has_value()) << "the node must stop on a bad configuration";
  if (*rc == 2 && sim.log_tail().find("needs module sim") != std::string::npos)
    GTEST_SKIP() << "clearbag_sim_node built without module sim";
  EXPECT_EQ(*rc, 2) << sim.log_tail();
  EXPECT_NE(sim.log_tail().find("fold_shade"), std::string::npos) << sim.log_tail();
  const std::string missing = graph->log_dir() + "/no_such_config.json";
  rt::Child& sim2 =
      graph->start_node("clearbag_sim_node", {"_world:=mujoco", "_config:=" + missing});
  const auto rc2 = sim2.wait_exit(20.0);
  ASSERT_TRUE(rc2.has_value());
  EXPECT_EQ(*rc2, 2) << sim2.log_tail();
  EXPECT_NE(sim2.log_tail().find("no_such_config.json"), std::string::npos) << sim2.log_tail();
}

// The MuJoCo world through ROS without lock-step (sim node world: mujoco, all nodes free-running
// on its /clock, as a graph on a real robot would be timed): a crumpled-bag grasp trial runs to a
// ground-truth TrialOutcome. The short loop of the lock-step test (3 s window, faster moves) keeps
// it to about half a minute. Skips when the sim node was built without module sim.
// Rubber tips: free-running, the grasp depends on when frames arrive, and on seed 0 the classical
// planner's tape grasps near the ball ran away in 2 of 3 runs at the 1.25 ms episode step (the
// step's known weak spot: tape pads on film over the ball; docs/design/runaway_rule.md). This test
// is of the graph, not of that spot; the lock-step tests run tape.
TEST(EndToEnd, MujocoWorldThroughRosEndsInAGroundTruthTrialOutcome) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  graph->nh().setParam("/use_sim_time", true);
  struct ResetSimTime {
    ~ResetSimTime() { ::ros::param::del("/use_sim_time"); }
  } reset;
  std::mutex mutex;
  std::optional<clearbag_msgs::TrialOutcome> outcome;
  auto outcome_sub = graph->nh().subscribe<clearbag_msgs::TrialOutcome>(
      "/clearbag/trial_outcome", 1,
      boost::function<void(const clearbag_msgs::TrialOutcomeConstPtr&)>(
          [&](const clearbag_msgs::TrialOutcomeConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            outcome = *m;
          }));
  Observer obs(graph->nh());
  rt::Child& sim =
      graph->start_node("clearbag_sim_node",
                        {"_world:=mujoco", "_bag:=crumpled", "_tips:=rubber", "_seed:=0",
                         "_camera_rate_hz:=10", "_cache_dir:=" + graph->log_dir() + "/sim_cache"});
  if (auto rc = sim.wait_exit(3.0);
      rc && *rc == 2 && sim.log_tail().find("needs module sim") != std::string::npos)
    GTEST_SKIP() << "clearbag_sim_node built without module sim";
  rt::Child& vision = graph->start_node("clearbag_vision_node",
                                        {"_planner:=classical", "_camera_model/model:=pinhole",
                                         "_camera_model/camera_eye_W:=[0.545,-0.139,0.3747]",
                                         "_camera_model/camera_target_W:=[0.545,0.086,-0.015]"});
  rt::Child& control = graph->start_node(
      "clearbag_control_node",
      {"_behaviour:=grasp", "_robot/realtime_priority:=0", "_robot/guard/velocity_scale:=1.0",
       "_denoiser/window_s:=3.0", "_executor/move_duration_s:=3.0",
       "_executor/lift_duration_s:=3.0", "_executor/hold_s:=1.0"});
  ASSERT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(obs.mutex);
        return obs.state.has_value();
      },
      60.0))
      << sim.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return obs.start.getNumSubscribers() > 0; }, 20.0))
      << control.log_tail();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  for (int i = 0; i < 3; ++i) {
    obs.start.publish(std_msgs::Empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(mutex);
        return outcome.has_value();
      },
      240.0))
      << control.log_tail() << vision.log_tail() << sim.log_tail();
  clearbag_msgs::TrialOutcome o;
  {
    std::lock_guard<std::mutex> l(mutex);
    o = *outcome;
  }
  std::printf(
      "[ measured ] MuJoCo trial through ROS, crumpled seed 0, rubber: %s after %.2f s of "
      "simulated time (%s)\n",
      o.outcome.c_str(), o.duration_s, o.detail.c_str());
  const std::set<std::string> classes{"success", "slipped_closing", "slipped_lifting", "ball_only",
                                      "unstable"};
  EXPECT_TRUE(classes.count(o.outcome)) << o.outcome;
  EXPECT_EQ(o.success, o.outcome == "success");
  EXPECT_NE(o.outcome, "unstable") << o.detail;
  EXPECT_GT(o.duration_s, 3.0);  // the de-noiser's window is 3 s of simulated time here
  {
    std::lock_guard<std::mutex> l(obs.mutex);
    EXPECT_FALSE(obs.any_bad_command);
    EXPECT_GT(obs.commands, 100u);
    EXPECT_TRUE(obs.phases.count("done") || obs.phases.count("aborted"));
    // The executor's view agrees with ground truth: an aborted grasp never lifted the bag.
    if (obs.phases.count("aborted")) EXPECT_FALSE(o.success);
  }
  control.stop();  // first, while /clock still runs
  vision.stop();
  sim.stop();
}

#ifdef CLEARBAG_ROS_HAVE_SIM
namespace {
// What a lock-step ROS trial and the in-process sim trial decided and how each ended.
struct LockstepComparison {
  clearbag::trials::TrialOutcome in_process;
  std::optional<clearbag_msgs::TrialOutcome> ros_outcome;
  clearbag_msgs::ControlStatus ros_status;  // the last status (with the de-noiser's decision)
  std::string logs;
  std::string info_relayed_when;  // late_camera_info: what let the camera_info through
};

std::string vector_param(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.17g,%.17g,%.17g]", v.x(), v.y(), v.z());
  return buf;
}

// `clearbag sim trial --fidelity full --bag crumpled --planner P --tips T --seed SEED` in process,
// with the given loop, on the graph's settled-bag cache.
clearbag::trials::TrialOutcome run_in_process(clearbag::rostest::RosGraph* graph,
                                              const clearbag::trials::TrialSpec& spec,
                                              const clearbag::trials::ClosedLoopConfig& loop) {
  namespace trials = clearbag::trials;
  trials::SimTrialConfig tc;
  tc.loop = loop;
  tc.cache_dir = graph->log_dir() + "/sim_cache";
  const double t0 = rt::now_s();
  auto o = trials::run_sim_trial(spec, tc, [](const std::string& name) {
    return clearbag::planners::make_planner({name, "", ""});
  });
  std::printf("[ measured ] in-process sim trial %s: %s, %.1f s wall\n", spec.key().c_str(),
              to_string(o.failure), rt::now_s() - t0);
  return o;
}

// The sim trial `spec` in process (or `in_process` when it already ran), then the same trial
// through the ROS graph in lock-step (sim node world: mujoco, vision node, control node with the
// same planner, tips, de-noiser and executor settings), on the same settled-bag cache.
// late_camera_info: the vision node's camera_info comes through this test, which holds it back
// until the vision node has planned a frame (without intrinsics: no pose) or logs that its first
// frame waits for it. This is the race a loaded machine can run into (camera_info on its
// own connection arrived after the first frame; docs/ros.md "Lock-step"), made deterministic.
LockstepComparison run_lockstep_comparison(
    clearbag::rostest::RosGraph* graph, const clearbag::trials::TrialSpec& spec,
    const clearbag::trials::ClosedLoopConfig& loop, const std::vector<std::string>& control_args,
    std::optional<clearbag::trials::TrialOutcome> in_process = std::nullopt,
    bool late_camera_info = false) {
  LockstepComparison r;
  const std::string cache = graph->log_dir() + "/sim_cache";
  const std::uint64_t seed = spec.seed;
  r.in_process = in_process ? *in_process : run_in_process(graph, spec, loop);

  graph->nh().setParam("/use_sim_time", true);
  struct ResetSimTime {
    ~ResetSimTime() { ::ros::param::del("/use_sim_time"); }
  } reset;
  std::mutex mutex;
  auto outcome_sub = graph->nh().subscribe<clearbag_msgs::TrialOutcome>(
      "/clearbag/trial_outcome", 1,
      boost::function<void(const clearbag_msgs::TrialOutcomeConstPtr&)>(
          [&](const clearbag_msgs::TrialOutcomeConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            r.ros_outcome = *m;
          }));
  Observer obs(graph->nh());
  const std::string relay_topic = "/clearbag_test/late_camera_info";
  std::mutex info_mutex;
  std::optional<sensor_msgs::CameraInfo> info;
  bool relaying = false;
  ::ros::Publisher relay_pub;
  ::ros::Subscriber info_sub;
  if (late_camera_info) {
    relay_pub = graph->nh().advertise<sensor_msgs::CameraInfo>(relay_topic, 1, true);
    info_sub = graph->nh().subscribe<sensor_msgs::CameraInfo>(
        "/camera/color/camera_info", 10,
        boost::function<void(const sensor_msgs::CameraInfoConstPtr&)>(
            [&](const sensor_msgs::CameraInfoConstPtr& m) {
              std::lock_guard<std::mutex> lock(info_mutex);
              info = *m;
              if (relaying) relay_pub.publish(*m);
            }));
  }
  const clearbag::sim::CameraParams camera = clearbag::sim::SimConfig().camera;
  const Eigen::Isometry3d X_WC = clearbag::sim::camera_pose_X_WC(camera);
  std::vector<std::string> sim_args{"_world:=mujoco",
                                    "_bag:=" + std::string(to_string(spec.bag)),
                                    "_tips:=" + std::string(to_string(spec.tips)),
                                    "_seed:=" + std::to_string(seed),
                                    "_camera_rate_hz:=30",
                                    "_lockstep:=true",
                                    "_max_real_time_factor:=0",
                                    "_cache_dir:=" + cache};
  rt::Child& sim = graph->start_node("clearbag_sim_node", sim_args);
  std::vector<std::string> vision_args{
      "_planner:=" + spec.planner, "_camera_model/model:=pinhole", "_lockstep:=true",
      "_camera_model/camera_eye_W:=" + vector_param(X_WC.translation()),
      "_camera_model/camera_target_W:=" + vector_param(camera.p_W_target)};
  if (late_camera_info) vision_args.push_back("_camera/info_topic:=" + relay_topic);
  rt::Child& vision = graph->start_node("clearbag_vision_node", vision_args);
  std::vector<std::string> args{"_behaviour:=grasp", "_robot/lockstep:=true", "_robot/rate_hz:=200",
                                "_robot/realtime_priority:=0",
                                "_robot/guard/velocity_scale:=1.0"};  // the sim trial's speeds
  args.insert(args.end(), control_args.begin(), control_args.end());
  rt::Child& control = graph->start_node("clearbag_control_node", args);
  auto logs = [&] {
    return "sim:\n" + sim.log_tail() + "\nvision:\n" + vision.log_tail() + "\ncontrol:\n" +
           control.log_tail();
  };
  std::atomic<bool> relay_stop{false};
  std::thread relay;
  if (late_camera_info)
    relay = std::thread([&] {
      const double t0 = rt::now_s();
      while (!relay_stop) {
        std::string when;
        if (obs.with([](Observer& o) { return o.proposals > 0; }))
          when = "after the vision node planned a frame";
        else if (vision.log_tail(1 << 20).find("first frame waits for " + relay_topic) !=
                 std::string::npos)
          when = "when the vision node's first frame waited for it";
        else if (rt::now_s() - t0 > 120.0)
          when = "after 120 s";
        std::lock_guard<std::mutex> lock(info_mutex);
        if (!when.empty() && info) {
          relaying = true;
          relay_pub.publish(*info);
          r.info_relayed_when = when;
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  struct JoinRelay {
    std::atomic<bool>& stop;
    std::thread& t;
    ~JoinRelay() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } join_relay{relay_stop, relay};
  EXPECT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(obs.mutex);
        return obs.state.has_value();
      },
      60.0))
      << logs();
  EXPECT_TRUE(obs.send_start(20.0)) << logs();
  const double t_start = rt::now_s();
  const bool ended = rt::wait_until(
      [&] {
        if (!control.running() || !sim.running()) return true;
        std::lock_guard<std::mutex> l(mutex);
        return r.ros_outcome.has_value();
      },
      400.0);
  EXPECT_TRUE(ended) << logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the status after the last cycle
  r.ros_status = obs.with([](Observer& o) { return o.status; });
  EXPECT_FALSE(obs.with([](Observer& o) { return o.any_bad_command; }));
  std::printf("[ measured ] lock-step ROS trial, seed %llu: %.1f s wall from the start signal\n",
              static_cast<unsigned long long>(seed), rt::now_s() - t_start);
  control.stop();  // first, while the sim node answers its cycles
  vision.stop();
  sim.stop();
  r.logs = logs();
  // The nodes' own lock-step counters (echo and cycle timeouts; frames held for camera_info,
  // rounded stamps; proposals without a pose), from their last lines.
  for (const std::string& log : {sim.log_tail(), vision.log_tail(), control.log_tail()}) {
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);)
      if (line.find("timeouts") != std::string::npos ||
          line.find("held for camera_info") != std::string::npos ||
          line.find("without a pose") != std::string::npos)
        std::printf("[ measured ] %s\n", line.c_str());
  }
  if (late_camera_info) {
    relay_stop = true;
    if (relay.joinable()) relay.join();
    std::lock_guard<std::mutex> lock(info_mutex);
    std::printf("[ measured ] late camera_info: let through %s\n", r.info_relayed_when.c_str());
  }
  return r;
}

// The stated tolerance (docs/ros.md, "Lock-step"): the same ground-truth outcome, the same
// de-noiser window size, the decided grasp within 1 mm and 1 degree, the end of the trial within
// 10 ms (so the decision in the same frame). Printed, so a rerun shows the actual differences
// (zero when the run is bit for bit the sim trial's).
void expect_same_trial(const LockstepComparison& r, std::uint64_t seed) {
  ASSERT_TRUE(r.ros_outcome) << r.logs;
  const auto& o = r.in_process;
  const std::string truth =
      o.details.value("ground_truth", std::string("(none: ") + to_string(o.failure) + ")");
  ASSERT_TRUE(o.grasp) << "the sim trial found no grasp: " << to_string(o.failure);
  ASSERT_TRUE(r.ros_status.decided) << r.logs;
  const Eigen::Vector3d p_ros(r.ros_status.decision_p_WG.x, r.ros_status.decision_p_WG.y,
                              r.ros_status.decision_p_WG.z);
  const double dp = (p_ros - o.grasp->p_WG).norm();
  double dtheta = std::abs(r.ros_status.decision_theta_rad - o.grasp->theta_rad);
  dtheta = std::min(dtheta, M_PI - dtheta);
  const int window = o.details.at("decision").value("window_size", -1);
  std::printf(
      "[ measured ] seed %llu: sim trial %s (grasp (%.6f, %.6f) m, %.4f rad, decided at %.4f s on "
      "%d); "
      "ROS lock-step %s (grasp (%.6f, %.6f) m, %.4f rad, decided at %.4f s on %u) after %.2f s of "
      "sim time; "
      "|dp| %.2e m, |dtheta| %.2e rad; %s\n",
      static_cast<unsigned long long>(seed), truth.c_str(), o.grasp->p_WG.x(), o.grasp->p_WG.y(),
      o.grasp->theta_rad, o.decide_time_s, window, r.ros_outcome->outcome.c_str(), p_ros.x(),
      p_ros.y(), r.ros_status.decision_theta_rad, r.ros_status.decision_time_s,
      r.ros_status.decision_window_size, r.ros_outcome->duration_s, dp, dtheta,
      r.ros_outcome->detail.c_str());
  // The end of the trial in simulated time: decision + execution there, the sim node's clock here
  // (the executor counts cycles of 5 ms; the world's clock sums its physics steps).
  const double end_s = o.decide_time_s + o.details.value("execute_sim_s", 0.0);
  std::printf(
      "[ measured ] seed %llu: trial ended at %.4f s of sim time in process, %.4f s through ROS\n",
      static_cast<unsigned long long>(seed), end_s, r.ros_outcome->duration_s);
  // Under overload a first frame can be planned before its camera_info has arrived (so without a
  // pose); the vision node holds a frame until then (docs/ros.md "Lock-step"), so the decision is
  // exact.
  EXPECT_NEAR(r.ros_outcome->duration_s, end_s, 0.0101)
      << "sim trial transitions: " << o.details.value("transitions", nlohmann::json::array()).dump()
      << "\n"
      << r.logs;
  EXPECT_EQ(r.ros_outcome->outcome, truth) << r.logs;
  EXPECT_EQ(static_cast<int>(r.ros_status.decision_window_size), window) << r.logs;
  EXPECT_LT(dp, 1e-3);
  EXPECT_LT(dtheta, 1.0 * M_PI / 180.0);
  // Where the film ended: the same physics step for step (a film that met another drag, or steps
  // out of phase, ends millimetres away).
  const double z_in_process = o.details.value("film_median_height_m", -1.0);
  std::printf("[ measured ] seed %llu: film median height %.9f m in process, %.9f m through ROS\n",
              static_cast<unsigned long long>(seed), z_in_process, r.ros_outcome->lift_height_m);
  EXPECT_NEAR(r.ros_outcome->lift_height_m, z_in_process, 1e-6) << r.logs;
}
// The short loop of the default-suite lock-step tests (de-noiser window 3 s, 3 s moves, 1 s hold),
// and the same settings as the control node's parameters.
clearbag::trials::ClosedLoopConfig short_loop() {
  clearbag::trials::ClosedLoopConfig loop;
  loop.denoiser.window_s = 3.0;
  loop.max_perceive_s = 3.05;
  loop.executor.move_duration_s = 3.0;
  loop.executor.lift_duration_s = 3.0;
  loop.executor.hold_s = 1.0;
  return loop;
}
const std::vector<std::string> kShortLoopArgs{
    "_denoiser/window_s:=3.0", "_executor/move_duration_s:=3.0", "_executor/lift_duration_s:=3.0",
    "_executor/hold_s:=1.0"};
}  // namespace

// Lock-step through ROS (sim node, vision node, control node: docs/ros.md "Lock-step") against the
// in-process sim trial on the same seed, with a shorter loop than the paper's (de-noiser window
// 3 s, faster moves) on both sides, to keep the default suite short. About a minute of wall time.
TEST(EndToEnd, LockstepTrialThroughRosEndsAsTheInProcessSimTrialWithAShortLoop) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const clearbag::trials::ClosedLoopConfig loop = short_loop();
  // With the camera_info held back until the vision node's first frame waits for it (the race
  // above, made deterministic): the result must still be the sim trial's.
  const auto r = run_lockstep_comparison(
      graph,
      {"classical", clearbag::trials::Tips::kTape, clearbag::trials::Bag::kCrumpled, 0,
       clearbag::trials::Fidelity::kFull},
      loop, kShortLoopArgs, std::nullopt, /*late_camera_info=*/true);
  EXPECT_EQ(r.info_relayed_when, "when the vision node's first frame waited for it") << r.logs;
  expect_same_trial(r, 0);
}

// The same on a grasp that succeeds (the one above may end in any class): border planner, rubber
// tips, the first crumpled seed of 0-3 whose in-process trial is a success, through ROS in
// lock-step. Shows that the ROS graph lifts and holds the bag exactly where the sim trial does.
// The sim node knows nothing of the controller's phase or plan: it applies the cycles' commands,
// and the film must end where the sim trial's did.
TEST(EndToEnd, LockstepTrialThroughRosSucceedsWhereTheInProcessSimTrialSucceeds) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const clearbag::trials::ClosedLoopConfig loop = short_loop();
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const clearbag::trials::TrialSpec spec{"border", clearbag::trials::Tips::kRubber,
                                           clearbag::trials::Bag::kCrumpled, seed,
                                           clearbag::trials::Fidelity::kFull};
    auto in_process = run_in_process(graph, spec, loop);
    if (in_process.failure != clearbag::trials::FailureMode::kNone) continue;
    const auto r = run_lockstep_comparison(graph, spec, loop, kShortLoopArgs, in_process);
    expect_same_trial(r, seed);
    ASSERT_TRUE(r.ros_outcome);
    EXPECT_EQ(r.ros_outcome->outcome, "success") << r.logs;
    return;
  }
  FAIL() << "no border + rubber crumpled trial of seeds 0-3 succeeded in process (short loop)";
}

// The same with the default (paper) loop: 10 s de-noiser window, about 32 s of simulated time.
// Long: runs only with CLEARBAG_ROS_LONG=1 (ctest -C long -L ros_long; tests/CMakeLists.txt).
TEST(EndToEnd, LockstepTrialThroughRosEndsAsClearbagSimTrialForSeeds0To2) {
  if (!std::getenv("CLEARBAG_ROS_LONG"))
    GTEST_SKIP() << "long test: CLEARBAG_ROS_LONG=1 (ctest -C long -L ros_long)";
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  for (std::uint64_t seed : {0, 1, 2}) {
    const auto r = run_lockstep_comparison(
        graph,
        {"classical", clearbag::trials::Tips::kTape, clearbag::trials::Bag::kCrumpled, seed,
         clearbag::trials::Fidelity::kFull},
        clearbag::trials::ClosedLoopConfig{}, {});
    expect_same_trial(r, seed);
  }
}
// The reachability scene (tests/common/reachability_script.hpp) through the ROS nodes: this test
// plays the vision node (the scripted proposals, 30 per second of simulated time, stamped with the
// sim node's joint-state time) against the MuJoCo sim node and the control node. The control
// node's pipeline decides on the unreachable cluster and replaces it by the same reachable one as
// on the kinematic robot (GraspPipeline.ReplacesAnUnreachableDecision...) and the MuJoCo robot in
// process (SimPipeline.ReplacesAnUnreachableDecision...). Only the choice is waited for.
TEST(EndToEnd, ReachabilityChoiceThroughRosReplacesTheUnreachableDecisionByTheSameCluster) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  graph->nh().setParam("/use_sim_time", true);
  struct ResetSimTime {
    ~ResetSimTime() { ::ros::param::del("/use_sim_time"); }
  } reset;
  Observer obs(graph->nh());
  auto proposals_pub =
      graph->nh().advertise<clearbag_msgs::GraspProposalArray>("/clearbag/proposals", 10);
  rt::Child& sim = graph->start_node(
      "clearbag_sim_node",
      {"_world:=mujoco", "_bag:=flat", "_tips:=rubber", "_seed:=1", "_camera_rate_hz:=0.2",
       "_render_period_s:=100", "_cache_dir:=" + graph->log_dir() + "/sim_cache"});
  if (auto rc = sim.wait_exit(3.0);
      rc && *rc == 2 && sim.log_tail().find("needs module sim") != std::string::npos)
    GTEST_SKIP() << "clearbag_sim_node built without module sim";
  rt::Child& control = graph->start_node("clearbag_control_node",
                                         {"_behaviour:=grasp", "_robot/realtime_priority:=0",
                                          "_executor/turn_before_carrying:=false"});
  auto logs = [&] { return "sim:\n" + sim.log_tail() + "\ncontrol:\n" + control.log_tail(); };
  ASSERT_TRUE(rt::wait_until(
      [&] { return obs.with([](Observer& o) { return o.state.has_value(); }); }, 120.0))
      << logs();
  ASSERT_TRUE(obs.send_start(30.0)) << logs();
  // One scripted proposal per 1/30 s of simulated time, until the control node has chosen.
  long k = 0;
  double next_s = -1.0;
  const bool chosen = rt::wait_until(
      [&] {
        const double t = obs.with([](Observer& o) { return o.state->stamp_s; });
        if (t >= next_s) {
          clearbag::PlanResult plan;
          clearbag::GraspProposal p;
          p.pose = clearbag::test::scripted_grasp(k++);
          p.stamp_s = t;
          p.score = 1.0;
          plan.proposals.push_back(p);
          proposals_pub.publish(
              cr::proposals_to_message(plan, "scripted", t, "base", "camera_color_optical_frame"));
          next_s = t + 1.0 / 30;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        return obs.with([](Observer& o) { return o.status.chosen; });
      },
      120.0);
  ASSERT_TRUE(chosen) << logs();
  const clearbag_msgs::ControlStatus st = obs.with([](Observer& o) { return o.status; });
  control.stop();
  sim.stop();
  ASSERT_TRUE(st.decided);
  const Eigen::Vector3d p_decided(st.decision_p_WG.x, st.decision_p_WG.y, st.decision_p_WG.z);
  const Eigen::Vector3d p_chosen(st.grasp_p_WG.x, st.grasp_p_WG.y, st.grasp_p_WG.z);
  std::printf(
      "[ measured ] ROS control node: decided (%.9f, %.9f) m, chose (%.9f, %.9f) m, %.6f rad%s\n",
      p_decided.x(), p_decided.y(), p_chosen.x(), p_chosen.y(), st.grasp_theta_rad,
      st.grasp_replaced ? " (replaced)" : "");
  EXPECT_LT((p_decided - clearbag::test::unreachable_grasp().p_WG).norm(), 1e-9);
  EXPECT_TRUE(st.grasp_replaced) << logs();
  EXPECT_LT((p_chosen - clearbag::test::reachable_grasp().p_WG).norm(), 1e-9) << logs();
  EXPECT_NEAR(st.grasp_theta_rad, clearbag::test::reachable_grasp().theta_rad, 0.05);
}

// The lock-step ROS trial against the in-process trial, outcome for outcome, on at least 5 seeds
// of which at least 3 succeed (border planner, rubber tips, crumpled bag, the short loop): the
// in-process trial runs on seeds 0, 1, ... until 3 successes and 5 seeds are in hand (at most 12),
// then each of those seeds runs through ROS and must end the same. Seeds are found, not fixed, so
// the test compares pipeline with pipeline whatever the physics makes of a seed.
// Long (several minutes): CLEARBAG_ROS_LONG=1 (ctest -C long -L ros_long).
TEST(EndToEnd, LockstepTrialThroughRosEqualsTheInProcessTrialOnFiveSeedsWithThreeSuccesses) {
  if (!std::getenv("CLEARBAG_ROS_LONG"))
    GTEST_SKIP() << "long test: CLEARBAG_ROS_LONG=1 (ctest -C long -L ros_long)";
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const clearbag::trials::ClosedLoopConfig loop = short_loop();
  std::vector<clearbag::trials::TrialOutcome> picked;
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 12 && (successes < 3 || picked.size() < 5); ++seed) {
    const clearbag::trials::TrialSpec spec{"border", clearbag::trials::Tips::kRubber,
                                           clearbag::trials::Bag::kCrumpled, seed,
                                           clearbag::trials::Fidelity::kFull};
    auto o = run_in_process(graph, spec, loop);
    if (!o.grasp) continue;  // nothing to compare through ROS beyond "no grasp"
    successes += o.failure == clearbag::trials::FailureMode::kNone;
    picked.push_back(o);
  }
  ASSERT_GE(successes, 3) << "fewer than 3 successes in process on seeds 0-11";
  ASSERT_GE(picked.size(), 5u);
  std::string table;
  for (const auto& in_process : picked) {
    const auto r =
        run_lockstep_comparison(graph, in_process.spec, loop, kShortLoopArgs, in_process);
    expect_same_trial(r, in_process.spec.seed);
    table += "seed " + std::to_string(in_process.spec.seed) + ": in process " +
             in_process.details.value("ground_truth", std::string("?")) + ", ROS " +
             (r.ros_outcome ? r.ros_outcome->outcome : std::string("(none)")) + "\n";
  }
  std::printf("[ measured ] lock-step vs in-process, border + rubber crumpled, short loop:\n%s",
              table.c_str());
}
#endif

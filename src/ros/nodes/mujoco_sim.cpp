// clearbag_sim_node, world: mujoco. The MuJoCo world of module sim (the Sawyer, its gripper,
// the table and the bag with the ball) behind the topics of a real Sawyer and RealSense, on
// simulated time: the node steps the physics, publishes /clock, and every other node runs with
// /use_sim_time true (sim.launch world:=mujoco sets it). See docs/ros.md, "The MuJoCo world".
#include <clearbag_msgs/ControlStatus.h>
#include <clearbag_msgs/GripperCommand.h>
#include <clearbag_msgs/GripperState.h>
#include <clearbag_msgs/LockstepCycle.h>
#include <clearbag_msgs/TrialOutcome.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Header.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/ros_config.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/grasp_outcome.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/sim_camera.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/sim_trial.hpp"

namespace cr = clearbag::ros;
namespace sim = clearbag::sim;
using clearbag::JointVector;

namespace {

struct Inbox {
  std::mutex mutex;
  std::condition_variable arrived;
  JointVector qdot = JointVector::Zero();
  double command_sim_s = -1e9;  // simulated time at which the newest command arrived
  // Header stamps of the newest command, LockstepCycle and proposals echo; empty before the
  // first (the world starts at t = 0, the stamp of a default message).
  std::optional<ros::Time> command_stamp, cycle_stamp, ack_stamp;
  std::optional<clearbag::GripperCommand> gripper;
  std::string state;            // the control node's (ControlStatus)
  bool trial_finished = false;  // the control node's pipeline reported its outcome (ControlStatus)
  std::uint64_t commands = 0, bad_commands = 0;
  clearbag_msgs::LockstepCycle cycle;  // lock-step: the newest
};

template <class T>
T param(const ros::NodeHandle& nh, const std::string& name, T fallback) {
  T v = fallback;
  nh.param(name, v, fallback);
  return v;
}

// Waits (polling ros::ok) until pred holds or timeout_s of wall time passes; true when it held.
template <class Pred>
bool wait_for(Inbox& inbox, double timeout_s, Pred pred) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(timeout_s));
  std::unique_lock<std::mutex> lock(inbox.mutex);
  while (!pred()) {
    if (!ros::ok() || std::chrono::steady_clock::now() >= until) return false;
    inbox.arrived.wait_for(lock, std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

int run_mujoco_sim(ros::NodeHandle& nh, ros::NodeHandle& pnh, const cr::SimNodeConfig& config) {
  sim::SimConfig wc;
  try {
    wc.bag = sim::parse_bag_state(param<std::string>(pnh, "bag", "crumpled"));
    wc.tips = sim::parse_tip_material(param<std::string>(pnh, "tips", "tape"));
    wc.seed = static_cast<std::uint64_t>(std::max(0, config.seed));
    wc.table_z_m =
        cr::load_robot_cell(pnh).table_z_m;  // the simulated table sits where the cell's is
    wc.validate();
  } catch (const clearbag::ConfigError& e) {
    ROS_FATAL("clearbag_sim_node: %s", e.what());
    return 2;
  }
  const std::string cache_dir = param<std::string>(pnh, "cache_dir", "out/sim_cache");
  const double lifted_height_m = param<double>(pnh, "lifted_height_m", 0.06);
  const double max_real_time_factor = param<double>(pnh, "max_real_time_factor", 1.0);
  const double control_period_s =
      0.005;  // physics advanced per command check, as the sim trial's 200 Hz

  sim::World world(wc);
  const auto t0 = std::chrono::steady_clock::now();
  if (!world.prepare(cache_dir)) {
    ROS_FATAL("clearbag_sim_node: the bag went unstable while settling: %s",
              world.status().reason.c_str());
    return 3;
  }
  world.restore_state(world.save_state());  // fresh and cached states step identically
  ROS_INFO("clearbag_sim_node (mujoco): %s bag, seed %llu, settled in %.1f s wall; ball inside: %s",
           sim::to_string(wc.bag).c_str(), static_cast<unsigned long long>(wc.seed),
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
           world.ball_inside_bag() ? "yes" : "no");
  const Eigen::Isometry3d X_WC = sim::camera_pose_X_WC(wc.camera);
  ROS_INFO(
      "clearbag_sim_node (mujoco): vision node camera_model: pinhole, camera_eye_W [%.17g, %.17g, "
      "%.17g], "
      "camera_target_W [%.17g, %.17g, %.17g] (the sim camera's X_WC by the same look_at)",
      X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(),
      wc.camera.p_W_target.x(), wc.camera.p_W_target.y(), wc.camera.p_W_target.z());
  if (config.lockstep)
    ROS_INFO(
        "clearbag_sim_node (mujoco): lock-step on: a joint state every %.0f ms step; run the "
        "control node with "
        "robot/lockstep true and robot/rate_hz %.0f",
        1e3 * control_period_s, 1.0 / control_period_s);

  Inbox inbox;
  const bool lockstep = config.lockstep;
  std::atomic<double> sim_now_s{world.time_s()};
  ros::Subscriber cmd_sub = nh.subscribe<intera_core_msgs::JointCommand>(
      config.robot.command_topic, 10,
      boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
          [&](const intera_core_msgs::JointCommandConstPtr& msg) {
            const auto qdot = cr::velocity_from_command(*msg);
            std::lock_guard<std::mutex> lock(inbox.mutex);
            if (!qdot) {
              ++inbox.bad_commands;
              return;
            }
            ++inbox.commands;
            inbox.qdot = *qdot;
            inbox.command_sim_s = sim_now_s;
            inbox.command_stamp = msg->header.stamp;
            inbox.arrived.notify_all();
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Subscriber grip_sub = nh.subscribe<clearbag_msgs::GripperCommand>(
      config.robot.gripper_command_topic, 10,
      boost::function<void(const clearbag_msgs::GripperCommandConstPtr&)>(
          [&](const clearbag_msgs::GripperCommandConstPtr& msg) {
            if (!std::isfinite(msg->opening_m) || !std::isfinite(msg->max_force_n)) return;
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.gripper = clearbag::GripperCommand{msg->opening_m, msg->max_force_n};
          }));
  ros::Subscriber status_sub = nh.subscribe<clearbag_msgs::ControlStatus>(
      "/clearbag/control_status", 10,
      boost::function<void(const clearbag_msgs::ControlStatusConstPtr&)>(
          [&](const clearbag_msgs::ControlStatusConstPtr& msg) {
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.state = msg->state;
            inbox.trial_finished = msg->finished;
          }));
  ros::Subscriber cycle_sub, ack_sub;
  if (lockstep) {
    cycle_sub = nh.subscribe<clearbag_msgs::LockstepCycle>(
        config.robot.lockstep_cycle_topic, 10,
        boost::function<void(const clearbag_msgs::LockstepCycleConstPtr&)>(
            [&](const clearbag_msgs::LockstepCycleConstPtr& msg) {
              std::lock_guard<std::mutex> lock(inbox.mutex);
              inbox.cycle = *msg;
              inbox.cycle_stamp = msg->header.stamp;
              inbox.arrived.notify_all();
            }),
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    ack_sub = nh.subscribe<std_msgs::Header>(
        config.proposals_ack_topic, 10,
        boost::function<void(const std_msgs::HeaderConstPtr&)>(
            [&](const std_msgs::HeaderConstPtr& msg) {
              std::lock_guard<std::mutex> lock(inbox.mutex);
              inbox.ack_stamp =
                  inbox.ack_stamp ? std::max(*inbox.ack_stamp, msg->stamp) : msg->stamp;
              inbox.arrived.notify_all();
            }),
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  // /robot/state as Sawyer's, latched: this world's robot is always enabled and clear.
  ros::Publisher state_pub =
      nh.advertise<intera_core_msgs::RobotAssemblyState>("/robot/state", 1, true);
  {
    intera_core_msgs::RobotAssemblyState st;
    st.homed = st.ready = st.enabled = true;
    state_pub.publish(st);
  }
  ros::Publisher js_pub = nh.advertise<sensor_msgs::JointState>(config.robot.joint_state_topic, 10);
  ros::Publisher grip_pub =
      nh.advertise<clearbag_msgs::GripperState>(config.robot.gripper_state_topic, 10);
  ros::Publisher color_pub = nh.advertise<sensor_msgs::Image>(config.color_topic, 2);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>(config.depth_topic, 2);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>(config.info_topic, 2, true);
  ros::Publisher outcome_pub =
      nh.advertise<clearbag_msgs::TrialOutcome>("/clearbag/trial_outcome", 1, true);
  ros::Publisher frame_time_pub;
  if (lockstep)
    frame_time_pub = nh.advertise<std_msgs::Float64>(config.lockstep_frame_time_topic, 10);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // The camera of `clearbag sim trial --fidelity full` (sim::SimCamera, live): same renders, same
  // sensor noise, same frame grid, so at the same simulated times the frames are the sim trial's,
  // bit for bit.
  sim::Renderer renderer(world);
  clearbag::trials::SimTrialConfig camera_config;
  camera_config.full_render_period_s = config.render_period_s;
  const auto camera = std::make_unique<sim::SimCamera>(sim::SimCamera::Mode::kLive, world, renderer,
                                                       camera_config.camera_config(), wc.seed);
  const auto K = sim::camera_intrinsics(wc.camera);
  const std::string optical_frame = "camera_color_optical_frame";
  const int steps_per_cycle =
      std::max(1, static_cast<int>(std::lround(control_period_s / world.timestep_s())));
  const double start_s = world.time_s();
  double next_state_s = start_s;
  std::uint64_t frames = 0, ack_timeouts = 0, cycle_timeouts = 0;
  bool reported = false;
  std::optional<clearbag::GripperCommand> applied_gripper;
  auto publish_clock = [&](double t) {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(t);
    clock_pub.publish(clock);
  };
  auto publish_state = [&](double t) {
    clearbag::JointState s = world.joint_state();
    s.stamp_s = t;
    sensor_msgs::JointState msg = cr::joint_state_to_message(s);
    msg.name.push_back("head_pan");
    msg.position.push_back(0.0);
    msg.velocity.push_back(0.0);
    msg.effort.push_back(0.0);
    clearbag_msgs::GripperState g;  // first: in lock-step a cycle needs both, with the same stamp
    g.header.stamp = msg.header.stamp;
    g.opening_m = world.gripper_opening_m();
    g.force_n = s.gripper_force_n;
    g.time_s = t;
    grip_pub.publish(g);
    js_pub.publish(msg);
  };

  // Lock-step: the first frame only once the vision and control nodes are connected (its echo
  // comes from the control node), with camera_info (latched) already out.
  info_pub.publish(cr::camera_info_to_message(K, start_s, optical_frame));
  if (lockstep) {
    ROS_INFO("clearbag_sim_node (mujoco): lock-step: waiting for the vision and control nodes");
    while (ros::ok() &&
           !(color_pub.getNumSubscribers() > 0 && depth_pub.getNumSubscribers() > 0 &&
             ack_sub.getNumPublishers() > 0 && cmd_sub.getNumPublishers() > 0 &&
             frame_time_pub.getNumSubscribers() > 0 && cycle_sub.getNumPublishers() > 0)) {
      publish_clock(start_s);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(
        std::chrono::milliseconds(500));  // camera_info reaches the vision node
  }
  bool in_step = false;  // lock-step: the control node answered the last step in time
  const auto wall0 = std::chrono::steady_clock::now();

  while (ros::ok()) {
    const double t = world.time_s();
    const ros::Time stamp(t);
    publish_clock(t);
    // The RealSense at camera_rate_hz of simulated time, on the sim trial's grid: frame k at the
    // first step at or after start + k / rate.
    if (!world.status().unstable &&
        t + 1e-9 >= start_s + static_cast<double>(frames) / config.camera_rate_hz) {
      const std::optional<clearbag::RgbdFrame> f = camera->next_frame();
      ++frames;
      if (f) {
        if (lockstep) {  // the frame's time to full precision (the image stamps are whole ns)
          std_msgs::Float64 ft;
          ft.data = t;
          frame_time_pub.publish(ft);
        }
        info_pub.publish(cr::camera_info_to_message(K, t, optical_frame));
        color_pub.publish(cr::image_to_message(f->color_bgr, t, optical_frame));
        // Lock-step: depth in metres (32FC1), exactly the sim trial's; otherwise millimetres
        // (16UC1) as a RealSense.
        depth_pub.publish(
            lockstep ? cr::image_to_message(f->depth_m, t, optical_frame)
                     : cr::image_to_message(clearbag::depth_m_to_mm(f->depth_m), t, optical_frame));
        if (lockstep && !wait_for(inbox, config.lockstep_timeout_s,
                                  [&] { return inbox.ack_stamp && *inbox.ack_stamp >= stamp; })) {
          if (!ros::ok()) break;
          ++ack_timeouts;
          ROS_WARN(
              "clearbag_sim_node (mujoco): lock-step: no echo of the frame at t=%.3f s within %.1f "
              "s; going on",
              t, config.lockstep_timeout_s);
        }
      }
    }
    bool cycle_in_time = false;
    if (lockstep) {  // a joint state every step: one command cycle each
      publish_state(t);
      auto answered = [&] { return inbox.command_stamp == stamp && inbox.cycle_stamp == stamp; };
      if (!in_step) {
        // Before the start signal (or after the control node fell silent): the clock stands
        // until a cycle answers this state; the state is sent again every 0.1 s meanwhile.
        while (ros::ok() && !wait_for(inbox, 0.1, answered)) {
          publish_clock(t);
          publish_state(t);
        }
        if (!ros::ok()) break;
        cycle_in_time = in_step = true;
      } else if (wait_for(inbox, config.lockstep_timeout_s, answered)) {
        cycle_in_time = true;
      } else {
        if (!ros::ok()) break;
        ++cycle_timeouts;
        in_step = false;
        ROS_WARN(
            "clearbag_sim_node (mujoco): lock-step: no command cycle for t=%.3f s within %.1f s; "
            "waiting",
            t, config.lockstep_timeout_s);
        continue;  // same step again: its state is re-sent until a cycle answers it
      }
    } else if (t + 1e-9 >= next_state_s) {  // joint states at joint_state_rate_hz of simulated time
      next_state_s += 1.0 / config.joint_state_rate_hz;
      publish_state(t);
    }
    std::string state;
    bool trial_finished = false;
    {
      std::lock_guard<std::mutex> lock(inbox.mutex);
      if (cycle_in_time) {
        // The cycle computed from this step's state: its command and its gripper command, here.
        world.command_joint_velocity(inbox.qdot);
        if (inbox.cycle.gripper_commanded)
          world.command_gripper(clearbag::GripperCommand{inbox.cycle.gripper_opening_m,
                                                         inbox.cycle.gripper_max_force_n});
        trial_finished = inbox.cycle.trial_finished;
      } else {
        const bool fresh = t - inbox.command_sim_s <= config.command_timeout_s;
        world.command_joint_velocity(fresh ? inbox.qdot : JointVector::Zero());
        if (inbox.gripper &&
            (!applied_gripper || applied_gripper->opening_m != inbox.gripper->opening_m ||
             applied_gripper->max_force_n != inbox.gripper->max_force_n)) {
          world.command_gripper(*inbox.gripper);
          applied_gripper = inbox.gripper;
        }
        trial_finished = inbox.trial_finished;
      }
      state = inbox.state;
    }
    // Over when the control node's pipeline reports its outcome, or the node stops.
    const bool finished = trial_finished || state == "stopped" || state == "stopping";
    if (!reported && (finished || world.status().unstable)) {
      reported = true;
      clearbag_msgs::TrialOutcome o;
      o.header.stamp = ros::Time(t);
      o.duration_s = t - start_s;
      if (world.status().unstable) {
        o.outcome = "unstable";
        o.detail = world.status().reason;
      } else {
        const sim::GraspOutcome truth = sim::classify_outcome(world, lifted_height_m);
        o.outcome = sim::to_string(truth);
        o.success = truth == sim::GraspOutcome::kSuccess;
        const auto& cap = world.capture();
        o.detail = std::string(trial_finished ? "pipeline finished" : "control node stopped") +
                   ", state " + state + "; n_caught " + std::to_string(cap.n_caught) +
                   ", n_slipped " + std::to_string(cap.n_slipped);
      }
      o.lift_height_m = world.film_heights(lifted_height_m).median_m;
      outcome_pub.publish(o);
      ROS_INFO("clearbag_sim_node (mujoco): trial outcome %s at t=%.2f s (%s)", o.outcome.c_str(),
               t, o.detail.c_str());
    }
    if (!world.status().unstable) world.step(steps_per_cycle);
    sim_now_s = world.time_s();
    // Never faster than max_real_time_factor x real time (slower when the physics is).
    if (max_real_time_factor > 0) {
      const auto due =
          wall0 +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>((world.time_s() - start_s) / max_real_time_factor));
      std::this_thread::sleep_until(due);
    }
  }
  spinner.stop();
  std::fprintf(stderr,
               "clearbag_sim_node (mujoco): %llu commands, %llu rejected, %llu frames (render %.1f "
               "s wall), sim %.2f s "
               "in %.2f s wall%s\n",
               static_cast<unsigned long long>(inbox.commands),
               static_cast<unsigned long long>(inbox.bad_commands),
               static_cast<unsigned long long>(frames), camera->render_wall_s(),
               world.time_s() - start_s,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
               lockstep ? (", lock-step: " + std::to_string(ack_timeouts) + " echo and " +
                           std::to_string(cycle_timeouts) + " cycle timeouts")
                              .c_str()
                        : "");
  return 0;
}

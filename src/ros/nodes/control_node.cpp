// clearbag_control_node: grasp proposals and Sawyer joint states in, JointCommand (velocity mode)
// out at a steady rate through the command guard.
//
// It publishes nothing until a start signal (std_msgs/Empty on start_topic) arrives and a joint
// state has been received: the original waited for Enter with a hand on the E-stop. A safe stop
// (zero velocity for stop_hold_s, then silence) follows stale joint states, NaN, a joint outside
// its limits, the stop topic or SIGINT. An E-stop, disable, error or collision reported by the
// robot
// (/robot/state, collision_detection_state) latches a stop too; the node then waits for the robot
// to be enabled and a new start, and begins again from a fresh perception. Parameters:
// config/ros.yaml (control_node section).
#include <clearbag_msgs/ControlStatus.h>
#include <clearbag_msgs/GraspProposalArray.h>
#include <intera_core_msgs/CollisionDetectionState.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <ros/ros.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Header.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <deque>
#include <mutex>
#include <vector>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/control_behaviour.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/markers.hpp"
#include "clearbag/ros/ros_camera.hpp"
#include "clearbag/ros/ros_robot.hpp"
#include "clearbag/ros/safety_latch.hpp"

namespace cr = clearbag::ros;

namespace {
std::atomic<bool> g_sigint{false};
void on_sigint(int) { g_sigint = true; }

// The proposals messages that arrived since the last command cycle, shared between the callback
// and the loop (oldest first, at most kMaxQueued). A message's age is wall time since it arrived;
// on simulated time (/use_sim_time) it is ROS time since the frame's stamp, so a simulation slower
// than real time (or holding its clock) does not age it.
struct ProposalInbox {
  static constexpr std::size_t kMaxQueued = 64;
  struct Item {
    cr::ProposalSet set;
    double received_s = 0.0;
  };
  std::mutex mutex;
  std::deque<Item> queue;
  std::uint64_t rejected = 0;
  std::uint64_t messages = 0,
                without_pose = 0;  // proposals messages, and those with no proposal in W
  ros::Publisher ack;              // lock-step: the stamp of each message, once it is in the inbox

  void on_message(const clearbag_msgs::GraspProposalArrayConstPtr& msg) {
    std::size_t bad = 0;
    auto proposals = cr::proposals_from_message(*msg, &bad);
    Item item;
    item.set.stamp_s = std::isfinite(msg->frame_stamp_s) && msg->frame_stamp_s > 0
                           ? msg->frame_stamp_s
                           : msg->header.stamp.toSec();
    if (!proposals.empty()) {
      item.set.best =
          proposals.front();  // the planner's best; without a pose it counts as not mappable
      item.set.stamp_s = proposals.front().stamp_s;
    } else {
      item.set.no_grasp_reason = msg->no_grasp_reason.empty() ? "unknown" : msg->no_grasp_reason;
    }
    item.received_s = ros::Time::isSimTime() ? item.set.stamp_s : cr::steady_now_s();
    {
      std::lock_guard<std::mutex> lock(mutex);
      rejected += bad;
      ++messages;
      if (!item.set.best || !item.set.best->pose) ++without_pose;
      if (queue.size() >= kMaxQueued) queue.pop_front();
      queue.push_back(std::move(item));
    }
    if (ack) ack.publish(msg->header);
  }
  // Moves the messages younger than max_age_s into `out` (cleared first).
  void take(double max_age_s, std::vector<cr::ProposalSet>& out) {
    out.clear();
    std::lock_guard<std::mutex> lock(mutex);
    const double now = ros::Time::isSimTime() ? ros::Time::now().toSec() : cr::steady_now_s();
    for (auto& item : queue)
      if (now - item.received_s <= max_age_s) out.push_back(std::move(item.set));
    queue.clear();
  }
};
// The pipeline's part of the status: for people (phase, decision, choice) and its outcome report.
void fill_pipeline_status(const cr::PipelineBehaviour& grasp, clearbag_msgs::ControlStatus& st) {
  namespace pl = clearbag::pipeline;
  const pl::GraspPipeline& p = grasp.pipeline();
  st.phase = grasp.phase_name();
  if (const auto& d = p.perception().decision) {
    st.decided = true;
    st.decision_p_WG.x = d->cluster.pose.p_WG.x();
    st.decision_p_WG.y = d->cluster.pose.p_WG.y();
    st.decision_p_WG.z = d->cluster.pose.p_WG.z();
    st.decision_theta_rad = d->cluster.pose.theta_rad;
    st.decision_time_s = d->decision_time_s;
    st.decision_window_size = static_cast<std::uint32_t>(d->window_size);
  }
  if (const auto& c = p.outcome().choice) {
    st.chosen = true;
    st.grasp_p_WG.x = c->grasp.p_WG.x();
    st.grasp_p_WG.y = c->grasp.p_WG.y();
    st.grasp_p_WG.z = c->grasp.p_WG.z();
    st.grasp_theta_rad = c->grasp.theta_rad;
    st.grasp_replaced = c->replaced;
  }
  st.finished = p.finished();
  st.outcome = pl::to_string(p.outcome().result);
  st.abort = clearbag::control::to_string(p.outcome().abort);
  st.abort_message = p.outcome().execution.abort_reason;
}

void log_decision(const cr::PipelineBehaviour& grasp, double stamp_s) {
  const auto& d = *grasp.pipeline().perception().decision;
  ROS_INFO(
      "clearbag_control_node: de-noiser decided (cycle of the joint state at %.4f s) at %.4f s "
      "after its "
      "first proposal on %d proposals (cluster %d, %.0f %%%s): p_WG (%.6f, %.6f, %.6f) m, theta "
      "%.6f rad",
      stamp_s, d.decision_time_s, d.window_size, d.cluster.size, 100 * d.cluster.share,
      d.early ? ", early" : "", d.cluster.pose.p_WG.x(), d.cluster.pose.p_WG.y(),
      d.cluster.pose.p_WG.z(), d.cluster.pose.theta_rad);
  if (const auto& c = grasp.pipeline().outcome().choice)
    ROS_INFO(
        "clearbag_control_node: chosen grasp p_WG (%.6f, %.6f, %.6f) m, theta %.6f rad%s (%zu dry "
        "runs, %.3f s)",
        c->grasp.p_WG.x(), c->grasp.p_WG.y(), c->grasp.p_WG.z(), c->grasp.theta_rad,
        c->replaced ? ", replacing the unreachable decision" : "", c->tried.size(), c->wall_s);
}

void log_outcome(const cr::PipelineBehaviour& grasp) {
  const auto& out = grasp.pipeline().outcome();
  for (const auto& t : out.execution.transitions)
    ROS_INFO("clearbag_control_node: t=%.2f s %s -> %s: %s", t.t_s,
             clearbag::control::to_string(t.from), clearbag::control::to_string(t.to),
             t.reason.c_str());
  ROS_INFO("clearbag_control_node: grasp %s%s", clearbag::pipeline::to_string(out.result),
           out.execution.abort_reason.empty() ? "" : (": " + out.execution.abort_reason).c_str());
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "clearbag_control_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  ros::NodeHandle nh, pnh("~");
  cr::ControlNodeConfig config;
  try {
    config = cr::load_control_node_config(pnh);
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_control_node: %s", e.what());
    return 2;
  }
  const clearbag::RobotDescription sawyer = clearbag::sawyer_description(config.cell.tool_length_m);
  // Bring-up speed: the executor's moves are stretched to the guard's velocity scale. Homing has
  // its own ratio (home_speed_ratio) of the unscaled limits; the guard caps both.
  const clearbag::control::ControllerConfig homing_limits = config.executor.controller;
  cr::scale_executor_speeds(config.executor, config.robot.guard.velocity_scale);
  std::unique_ptr<cr::RosRobot> robot_ptr;
  try {
    robot_ptr = std::make_unique<cr::RosRobot>(nh, config.robot, sawyer);
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_control_node: %s", e.what());
    return 2;
  }
  cr::RosRobot& robot = *robot_ptr;
  std::unique_ptr<cr::ControlBehaviour> behaviour;
  cr::PipelineBehaviour* grasp = nullptr;  // owned by `behaviour`
  // A fresh behaviour (a new pipeline: new de-noiser, new executor): at start-up and after a
  // robot-state stop, so a restart never resumes the old target.
  auto make_behaviour = [&] {
    clearbag::control::HomingConfig homing_config;
    homing_config.gain_1_s = config.home_gain_1_s;
    homing_config.speed_ratio = config.home_speed_ratio;
    const clearbag::control::ArmModel model(sawyer);
    const clearbag::control::HomingController homing(model, sawyer.q_neutral, homing_config,
                                                     homing_limits);
    grasp = nullptr;
    if (config.behaviour == "grasp") {
      grasp = new cr::PipelineBehaviour(model, config.pipeline_config(), homing);
      behaviour.reset(grasp);
    } else {
      behaviour = std::make_unique<cr::HomeBehaviour>(homing);
    }
  };
  try {
    make_behaviour();
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_control_node: %s", e.what());
    return 2;
  }

  // The robot's own state: any E-stop, disable, error or collision latches (safety_latch.hpp).
  std::mutex latch_mutex;
  cr::SafetyLatch latch(config.require_robot_state);
  std::atomic<bool> running{false};
  auto on_latch = [&](bool latched_now) {
    if (!latched_now) return;
    if (running) robot.stop_for_robot_state();  // zero from the next command cycle
    ROS_WARN(
        "clearbag_control_node: robot reports %s: stop latched; enable the robot and send a new "
        "start",
        cr::to_string(latch.latch_cause()));
  };
  ros::Subscriber robot_state_sub = nh.subscribe<intera_core_msgs::RobotAssemblyState>(
      config.robot_state_topic, 10,
      boost::function<void(const intera_core_msgs::RobotAssemblyStateConstPtr&)>(
          [&](const intera_core_msgs::RobotAssemblyStateConstPtr& m) {
            cr::RobotAssembly a;
            a.enabled = m->enabled;
            a.stopped = m->stopped;
            a.error = m->error;
            a.estop_button = m->estop_button;
            a.estop_source = m->estop_source;
            std::lock_guard<std::mutex> lock(latch_mutex);
            on_latch(latch.on_robot_state(a));
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Subscriber collision_sub;
  if (!config.collision_topic.empty())
    collision_sub = nh.subscribe<intera_core_msgs::CollisionDetectionState>(
        config.collision_topic, 10,
        boost::function<void(const intera_core_msgs::CollisionDetectionStateConstPtr&)>(
            [&](const intera_core_msgs::CollisionDetectionStateConstPtr& m) {
              std::lock_guard<std::mutex> lock(latch_mutex);
              on_latch(latch.on_collision(m->collision_state));
            }));

  std::atomic<bool> start_requested{false}, stop_requested{false};
  ProposalInbox inbox;
  if (config.robot.lockstep)
    inbox.ack = nh.advertise<std_msgs::Header>(config.proposals_ack_topic, 10);
  ros::Subscriber proposals_sub = nh.subscribe<clearbag_msgs::GraspProposalArray>(
      config.proposals_topic, 2, &ProposalInbox::on_message, &inbox);
  ros::Subscriber start_sub = nh.subscribe<std_msgs::Empty>(
      config.start_topic, 1,
      boost::function<void(const std_msgs::EmptyConstPtr&)>(
          [&](const std_msgs::EmptyConstPtr&) { start_requested = true; }));
  ros::Subscriber stop_sub = nh.subscribe<std_msgs::Empty>(
      config.stop_topic, 1,
      boost::function<void(const std_msgs::EmptyConstPtr&)>(
          [&](const std_msgs::EmptyConstPtr&) { stop_requested = true; }));
  ros::Publisher status_pub =
      nh.advertise<clearbag_msgs::ControlStatus>(config.status_topic, 5, true);
  ros::Publisher markers_pub =
      nh.advertise<visualization_msgs::MarkerArray>(config.markers_topic, 1);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  enum class State {
    kWaitingForStart,
    kRunning,
    kStopping,
    kStopped
  } state = State::kWaitingForStart;
  auto state_name = [&] {
    switch (state) {
      case State::kWaitingForStart:
        return "waiting_for_start";
      case State::kRunning:
        return "running";
      case State::kStopping:
        return "stopping";
      case State::kStopped:
        return "stopped";
    }
    return "";
  };
  std::string stop_reason;
  bool reported_grasp = false;
  std::vector<cr::ProposalSet> arrived;  // this cycle's proposals messages (reused: no allocation)
  arrived.reserve(ProposalInbox::kMaxQueued);
  std::uint64_t loop_cycles = 0;
  double last_status_s = 0.0;
  ROS_INFO("clearbag_control_node: behaviour %s, JointCommand at %.0f Hz on %s; waiting for %s",
           behaviour->name().c_str(), config.robot.rate_hz, config.robot.command_topic.c_str(),
           config.start_topic.c_str());

  // The status is latched: published at 10 Hz, at once on every state change (a stop can go from
  // kRunning to kStopped in less than 0.1 s) and once more before exiting, so a listener always
  // sees the stop reason.
  auto publish_status = [&] {
    clearbag_msgs::ControlStatus st;
    st.header.stamp = ros::Time::now();
    st.state = state_name();
    st.stop_reason = stop_reason;
    st.behaviour = behaviour->name();
    if (grasp) fill_pipeline_status(*grasp, st);
    const cr::RosRobotStats s = robot.stats();
    st.joint_state_age_s = std::min(robot.joint_state_age_s(), 1e9);
    st.cycles = s.cycles;
    st.rejected_joint_states = s.states_rejected;
    {
      std::lock_guard<std::mutex> lock(inbox.mutex);
      st.rejected_proposals = inbox.rejected;
    }
    status_pub.publish(st);
  };
  State published_state = state;

  while (ros::ok()) {
    robot.wait_for_next_cycle();  // paces the loop on the command thread (never longer than 5
                                  // periods)
    ++loop_cycles;
    const bool interrupt = g_sigint || stop_requested.exchange(false);
    if (state == State::kWaitingForStart) {
      if (g_sigint) break;
      if (start_requested.exchange(false)) {
        bool robot_ready = false;
        std::string not_ready;
        {
          std::lock_guard<std::mutex> lock(latch_mutex);
          robot_ready = latch.request_start();
          if (robot_ready)
            running = true;
          else
            not_ready = cr::to_string(latch.current_cause());
        }
        if (!robot_ready) {
          ROS_WARN(
              "clearbag_control_node: start ignored: the robot reports %s on %s (enable it first)",
              not_ready.c_str(), config.robot_state_topic.c_str());
        } else if (!robot.gripper_ready()) {
          running = false;
          ROS_WARN(
              "clearbag_control_node: start ignored: the gripper is not ready (calibrating, moving "
              "or in error) on %s",
              config.robot.intera_gripper.state_topic.c_str());
        } else if (robot.has_state() &&
                   robot.joint_state_age_s() < config.robot.guard.joint_state_timeout_s) {
          robot.enable();
          {
            std::lock_guard<std::mutex> lock(latch_mutex);
            if (latch.latched())
              robot.stop_for_robot_state();  // latched between the check and enable()
          }
          state = State::kRunning;
          stop_reason.clear();
          ROS_INFO("clearbag_control_node: started");
        } else {
          ROS_WARN("clearbag_control_node: start ignored: no fresh joint state on %s",
                   config.robot.joint_state_topic.c_str());
        }
      }
    } else if (state == State::kRunning) {
      start_requested = false;  // a repeated start while running means nothing
      if (interrupt) robot.request_stop();
      const cr::RosRobotStats s = robot.stats();
      if (cr::is_stopped(s.status)) {
        state = State::kStopping;
        running = false;
        stop_reason = cr::to_string(s.status);
        if (s.status == cr::GuardStatus::kStoppedRobotState) {
          std::lock_guard<std::mutex> lock(latch_mutex);
          stop_reason += std::string(": ") + cr::to_string(latch.latch_cause());
        }
        ROS_WARN("clearbag_control_node: safe stop: %s", stop_reason.c_str());
        if (grasp && !grasp->pipeline().finished()) {
          // The grasp's run ends here, aborted as "robot stopped", on the last joint state's stamp.
          grasp->robot_stopped(robot.read_state().stamp_s);
          if (!reported_grasp) {
            reported_grasp = true;
            log_outcome(*grasp);
          }
        }
      } else if (robot.in_cycle()) {  // lock-step: only on a cycle of the sim node, so time counts
                                      // its steps
        const clearbag::JointState js = robot.read_state();
        inbox.take(config.max_proposal_age_s, arrived);
        const bool was_deciding = grasp && !grasp->pipeline().decided();
        const clearbag::JointVector qdot =
            behaviour->step(js, arrived, robot.control_period_s(), robot);
        if (was_deciding && grasp->pipeline().decided()) log_decision(*grasp, js.stamp_s);
        if (grasp && grasp->pipeline().finished() && !reported_grasp) {
          reported_grasp = true;
          log_outcome(*grasp);
        }
        robot.set_cycle_trial_finished(grasp && grasp->pipeline().finished());
        robot.command_joint_velocity(qdot);
      }
    } else if (state == State::kStopping) {
      if (robot.quiet() && robot.stats().status == cr::GuardStatus::kStoppedRobotState &&
          !g_sigint) {
        // The robot stopped itself (E-stop, disable, error, collision): a pause, not an exit. Begin
        // again from nothing: a new behaviour and an empty inbox, after a new start.
        make_behaviour();
        {
          std::lock_guard<std::mutex> lock(inbox.mutex);
          inbox.queue.clear();
        }
        reported_grasp = false;
        start_requested = false;
        state = State::kWaitingForStart;
        ROS_INFO(
            "clearbag_control_node: stopped by the robot's state; waiting for the robot to be "
            "enabled and a new start");
      } else if (robot.quiet()) {
        state = State::kStopped;
        if (config.exit_when_stopped || g_sigint) {
          ROS_INFO("clearbag_control_node: stopped (%s), exiting", stop_reason.c_str());
          break;
        }
        state = State::kWaitingForStart;
      }
    }
    if (state == State::kWaitingForStart && g_sigint) break;
    const double now = cr::steady_now_s();
    if (now - last_status_s >= 0.1 || state != published_state) {
      last_status_s = now;
      published_state = state;
      publish_status();
      if (grasp && markers_pub.getNumSubscribers() > 0)
        markers_pub.publish(cr::control_markers(grasp->pipeline().denoiser(), config.cell, "base",
                                                ros::Time::now().toSec()));
    }
  }
  publish_status();
  // roscpp sends on its own threads: give the last status a moment to leave before shutdown.
  ros::WallDuration(0.2).sleep();
  robot.shutdown();
  const cr::RosRobotStats s = robot.stats();
  std::uint64_t messages, without_pose;
  {
    std::lock_guard<std::mutex> lock(inbox.mutex);
    messages = inbox.messages;
    without_pose = inbox.without_pose;
  }
  std::fprintf(
      stderr,
      "clearbag_control_node: %llu cycles, %llu commands published, %llu late cycles, %llu joint "
      "states "
      "rejected; %llu proposals messages, %llu without a pose in W\n",
      static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.published),
      static_cast<unsigned long long>(s.late_cycles),
      static_cast<unsigned long long>(s.states_rejected), static_cast<unsigned long long>(messages),
      static_cast<unsigned long long>(without_pose));
  spinner.stop();
  ros::shutdown();
  return 0;
}

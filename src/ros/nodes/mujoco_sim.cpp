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
#include "clearbag/sim/sim_config_json.hpp"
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

// The world's settings: the `sim` section of the system configuration file that the private
// parameter `config` names (`clearbag config print`'s form; none: the defaults), then the node's
// parameters (bag, tips, seed; the table from the robot cell, so the simulated table sits where
// the cell's is). Throws InputError naming the file, ConfigError naming the field.
sim::SimConfig world_config(const ros::NodeHandle& pnh, const cr::SimNodeConfig& config) {
  sim::SimConfig wc;
  if (const auto path = param<std::string>(pnh, "config", ""); !path.empty())
    clearbag::detail::load_json_config(path, "the system configuration file",
                                       [&](const nlohmann::json& j) {
                                         if (j.is_object() && j.contains("sim"))
                                           sim::read_sim_config(j.at("sim"), "sim", wc);
                                         return 0;
                                       });
  wc.bag = sim::parse_bag_state(param<std::string>(pnh, "bag", "crumpled"));
  wc.tips = sim::parse_tip_material(param<std::string>(pnh, "tips", "tape"));
  wc.seed = static_cast<std::uint64_t>(std::max(0, config.seed));
  wc.table_z_m = cr::load_robot_cell(pnh).table_z_m;
  wc.validate();
  return wc;
}

// The node around a prepared world: its topics, the camera, and the loop that steps the physics.
class MujocoSim {
 public:
  MujocoSim(ros::NodeHandle& nh, const ros::NodeHandle& pnh, const cr::SimNodeConfig& config,
            const sim::SimConfig& wc, sim::World& world)
      : nh_(nh),
        config_(config),
        wc_(wc),
        world_(world),
        lockstep_(config.lockstep),
        lifted_height_m_(param<double>(pnh, "lifted_height_m", 0.06)),
        max_real_time_factor_(param<double>(pnh, "max_real_time_factor", 1.0)),
        sim_now_s_(world.time_s()) {}

  static constexpr double kControlPeriodS =
      0.005;  // physics advanced per command check, as the sim trial's 200 Hz

  // Until ROS shuts down; then the totals on stderr.
  void run();

 private:
  enum class Cycle { kInTime, kFreeRunning, kRetry, kShutdown };
  void subscribe();
  void advertise();
  void start_camera();
  void wait_for_lockstep_peers();
  bool publish_frame_if_due(double t, const ros::Time& stamp);
  Cycle publish_state_and_wait(double t, const ros::Time& stamp);
  void apply_commands(double t, bool cycle_in_time, std::string& state, bool& trial_finished);
  void report_outcome_if_over(double t, bool trial_finished, const std::string& state);
  void pace() const;
  void publish_clock(double t);
  void publish_state(double t);
  void print_totals() const;

  ros::NodeHandle& nh_;
  const cr::SimNodeConfig& config_;
  const sim::SimConfig& wc_;
  sim::World& world_;
  const bool lockstep_;
  const double lifted_height_m_, max_real_time_factor_;
  Inbox inbox_;
  std::atomic<double> sim_now_s_;
  ros::Subscriber cmd_sub_, grip_sub_, status_sub_, cycle_sub_, ack_sub_;
  ros::Publisher clock_pub_, state_pub_, js_pub_, grip_pub_, color_pub_, depth_pub_, info_pub_,
      outcome_pub_, frame_time_pub_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::SimCamera> camera_;
  clearbag::PinholeIntrinsics K_;
  const std::string optical_frame_ = "camera_color_optical_frame";
  int steps_per_cycle_ = 1;
  double start_s_ = 0.0, next_state_s_ = 0.0;
  std::uint64_t frames_ = 0, ack_timeouts_ = 0, cycle_timeouts_ = 0;
  bool reported_ = false;
  bool in_step_ = false;  // lock-step: the control node answered the last step in time
  std::optional<clearbag::GripperCommand> applied_gripper_;
  std::chrono::steady_clock::time_point wall0_;
};

void MujocoSim::subscribe() {
  Inbox& inbox = inbox_;
  cmd_sub_ = nh_.subscribe<intera_core_msgs::JointCommand>(
      config_.robot.command_topic, 10,
      boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
          [this, &inbox](const intera_core_msgs::JointCommandConstPtr& msg) {
            const auto qdot = cr::velocity_from_command(*msg);
            std::lock_guard<std::mutex> lock(inbox.mutex);
            if (!qdot) {
              ++inbox.bad_commands;
              return;
            }
            ++inbox.commands;
            inbox.qdot = *qdot;
            inbox.command_sim_s = sim_now_s_;
            inbox.command_stamp = msg->header.stamp;
            inbox.arrived.notify_all();
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  grip_sub_ = nh_.subscribe<clearbag_msgs::GripperCommand>(
      config_.robot.gripper_command_topic, 10,
      boost::function<void(const clearbag_msgs::GripperCommandConstPtr&)>(
          [&inbox](const clearbag_msgs::GripperCommandConstPtr& msg) {
            if (!std::isfinite(msg->opening_m) || !std::isfinite(msg->max_force_n)) return;
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.gripper = clearbag::GripperCommand{msg->opening_m, msg->max_force_n};
          }));
  status_sub_ = nh_.subscribe<clearbag_msgs::ControlStatus>(
      "/clearbag/control_status", 10,
      boost::function<void(const clearbag_msgs::ControlStatusConstPtr&)>(
          [&inbox](const clearbag_msgs::ControlStatusConstPtr& msg) {
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.state = msg->state;
            inbox.trial_finished = msg->finished;
          }));
  if (!lockstep_) return;
  cycle_sub_ = nh_.subscribe<clearbag_msgs::LockstepCycle>(
      config_.robot.lockstep_cycle_topic, 10,
      boost::function<void(const clearbag_msgs::LockstepCycleConstPtr&)>(
          [&inbox](const clearbag_msgs::LockstepCycleConstPtr& msg) {
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.cycle = *msg;
            inbox.cycle_stamp = msg->header.stamp;
            inbox.arrived.notify_all();
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ack_sub_ = nh_.subscribe<std_msgs::Header>(
      config_.proposals_ack_topic, 10,
      boost::function<void(const std_msgs::HeaderConstPtr&)>(
          [&inbox](const std_msgs::HeaderConstPtr& msg) {
            std::lock_guard<std::mutex> lock(inbox.mutex);
            inbox.ack_stamp = inbox.ack_stamp ? std::max(*inbox.ack_stamp, msg->stamp) : msg->stamp;
            inbox.arrived.notify_all();
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

void MujocoSim::advertise() {
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  // /robot/state as Sawyer's, latched: this world's robot is always enabled and clear.
  state_pub_ = nh_.advertise<intera_core_msgs::RobotAssemblyState>("/robot/state", 1, true);
  {
    intera_core_msgs::RobotAssemblyState st;
    st.homed = st.ready = st.enabled = true;
    state_pub_.publish(st);
  }
  js_pub_ = nh_.advertise<sensor_msgs::JointState>(config_.robot.joint_state_topic, 10);
  grip_pub_ = nh_.advertise<clearbag_msgs::GripperState>(config_.robot.gripper_state_topic, 10);
  color_pub_ = nh_.advertise<sensor_msgs::Image>(config_.color_topic, 2);
  depth_pub_ = nh_.advertise<sensor_msgs::Image>(config_.depth_topic, 2);
  info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>(config_.info_topic, 2, true);
  outcome_pub_ = nh_.advertise<clearbag_msgs::TrialOutcome>("/clearbag/trial_outcome", 1, true);
  if (lockstep_)
    frame_time_pub_ = nh_.advertise<std_msgs::Float64>(config_.lockstep_frame_time_topic, 10);
}

// The camera of `clearbag sim trial --fidelity full` (sim::SimCamera, live): same renders, same
// sensor noise, same frame grid, so at the same simulated times the frames are the sim trial's,
// bit for bit.
void MujocoSim::start_camera() {
  renderer_ = std::make_unique<sim::Renderer>(world_);
  clearbag::trials::SimTrialConfig camera_config;
  camera_config.full_render_period_s = config_.render_period_s;
  camera_ = std::make_unique<sim::SimCamera>(sim::SimCamera::Mode::kLive, world_, *renderer_,
                                             camera_config.camera_config(), wc_.seed);
  K_ = sim::camera_intrinsics(wc_.camera);
}

void MujocoSim::publish_clock(double t) {
  rosgraph_msgs::Clock clock;
  clock.clock = ros::Time(t);
  clock_pub_.publish(clock);
}

void MujocoSim::publish_state(double t) {
  clearbag::JointState s = world_.joint_state();
  s.stamp_s = t;
  sensor_msgs::JointState msg = cr::joint_state_to_message(s);
  msg.name.push_back("head_pan");
  msg.position.push_back(0.0);
  msg.velocity.push_back(0.0);
  msg.effort.push_back(0.0);
  clearbag_msgs::GripperState g;  // first: in lock-step a cycle needs both, with the same stamp
  g.header.stamp = msg.header.stamp;
  g.opening_m = world_.gripper_opening_m();
  g.force_n = s.gripper_force_n;
  g.time_s = t;
  grip_pub_.publish(g);
  js_pub_.publish(msg);
}

// Lock-step: the first frame only once the vision and control nodes are connected (its echo
// comes from the control node), with camera_info (latched) already out.
void MujocoSim::wait_for_lockstep_peers() {
  ROS_INFO("clearbag_sim_node (mujoco): lock-step: waiting for the vision and control nodes");
  while (ros::ok() &&
         !(color_pub_.getNumSubscribers() > 0 && depth_pub_.getNumSubscribers() > 0 &&
           ack_sub_.getNumPublishers() > 0 && cmd_sub_.getNumPublishers() > 0 &&
           frame_time_pub_.getNumSubscribers() > 0 && cycle_sub_.getNumPublishers() > 0)) {
    publish_clock(start_s_);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(
      std::chrono::milliseconds(500));  // camera_info reaches the vision node
}

// The RealSense at camera_rate_hz of simulated time, on the sim trial's grid: frame k at the
// first step at or after start + k / rate. In lock-step it then waits for the frame's echo.
// False when ROS shuts down meanwhile.
bool MujocoSim::publish_frame_if_due(double t, const ros::Time& stamp) {
  if (world_.status().unstable ||
      t + 1e-9 < start_s_ + static_cast<double>(frames_) / config_.camera_rate_hz)
    return true;
  const std::optional<clearbag::RgbdFrame> f = camera_->next_frame();
  ++frames_;
  if (!f) return true;
  if (lockstep_) {  // the frame's time to full precision (the image stamps are whole ns)
    std_msgs::Float64 ft;
    ft.data = t;
    frame_time_pub_.publish(ft);
  }
  info_pub_.publish(cr::camera_info_to_message(K_, t, optical_frame_));
  color_pub_.publish(cr::image_to_message(f->color_bgr, t, optical_frame_));
  // Lock-step: depth in metres (32FC1), exactly the sim trial's; otherwise millimetres (16UC1) as
  // a RealSense.
  depth_pub_.publish(
      lockstep_ ? cr::image_to_message(f->depth_m, t, optical_frame_)
                : cr::image_to_message(clearbag::depth_m_to_mm(f->depth_m), t, optical_frame_));
  if (lockstep_ && !wait_for(inbox_, config_.lockstep_timeout_s,
                             [&] { return inbox_.ack_stamp && *inbox_.ack_stamp >= stamp; })) {
    if (!ros::ok()) return false;
    ++ack_timeouts_;
    ROS_WARN(
        "clearbag_sim_node (mujoco): lock-step: no echo of the frame at t=%.3f s within %.1f s; "
        "going on",
        t, config_.lockstep_timeout_s);
  }
  return true;
}

// The joint state of this step. Lock-step: one every step, and the command cycle that answers it
// (kRetry: none in time, the same step again); otherwise at joint_state_rate_hz of simulated
// time (kFreeRunning).
MujocoSim::Cycle MujocoSim::publish_state_and_wait(double t, const ros::Time& stamp) {
  if (!lockstep_) {
    if (t + 1e-9 >= next_state_s_) {
      next_state_s_ += 1.0 / config_.joint_state_rate_hz;
      publish_state(t);
    }
    return Cycle::kFreeRunning;
  }
  publish_state(t);
  auto answered = [&] { return inbox_.command_stamp == stamp && inbox_.cycle_stamp == stamp; };
  if (!in_step_) {
    // Before the start signal (or after the control node fell silent): the clock stands until a
    // cycle answers this state; the state is sent again every 0.1 s meanwhile.
    while (ros::ok() && !wait_for(inbox_, 0.1, answered)) {
      publish_clock(t);
      publish_state(t);
    }
    if (!ros::ok()) return Cycle::kShutdown;
    in_step_ = true;
    return Cycle::kInTime;
  }
  if (wait_for(inbox_, config_.lockstep_timeout_s, answered)) return Cycle::kInTime;
  if (!ros::ok()) return Cycle::kShutdown;
  ++cycle_timeouts_;
  in_step_ = false;
  ROS_WARN(
      "clearbag_sim_node (mujoco): lock-step: no command cycle for t=%.3f s within %.1f s; "
      "waiting",
      t, config_.lockstep_timeout_s);
  return Cycle::kRetry;
}

// The commands into the world: in lock-step the cycle computed from this step's state (its
// command and gripper command); otherwise the newest command while fresh (zero after
// command_timeout_s, as Sawyer) and each new gripper command once.
void MujocoSim::apply_commands(double t, bool cycle_in_time, std::string& state,
                               bool& trial_finished) {
  std::lock_guard<std::mutex> lock(inbox_.mutex);
  if (cycle_in_time) {
    world_.command_joint_velocity(inbox_.qdot);
    if (inbox_.cycle.gripper_commanded)
      world_.command_gripper(clearbag::GripperCommand{inbox_.cycle.gripper_opening_m,
                                                      inbox_.cycle.gripper_max_force_n});
    trial_finished = inbox_.cycle.trial_finished;
  } else {
    const bool fresh = t - inbox_.command_sim_s <= config_.command_timeout_s;
    world_.command_joint_velocity(fresh ? inbox_.qdot : JointVector::Zero());
    if (inbox_.gripper &&
        (!applied_gripper_ || applied_gripper_->opening_m != inbox_.gripper->opening_m ||
         applied_gripper_->max_force_n != inbox_.gripper->max_force_n)) {
      world_.command_gripper(*inbox_.gripper);
      applied_gripper_ = inbox_.gripper;
    }
    trial_finished = inbox_.trial_finished;
  }
  state = inbox_.state;
}

// The ground truth outcome, once: when the control node's pipeline reports its outcome, when the
// node stops, or when the physics goes unstable.
void MujocoSim::report_outcome_if_over(double t, bool trial_finished, const std::string& state) {
  const bool finished = trial_finished || state == "stopped" || state == "stopping";
  if (reported_ || !(finished || world_.status().unstable)) return;
  reported_ = true;
  clearbag_msgs::TrialOutcome o;
  o.header.stamp = ros::Time(t);
  o.duration_s = t - start_s_;
  if (world_.status().unstable) {
    o.outcome = "unstable";
    o.detail = world_.status().reason;
  } else {
    const sim::GraspOutcome truth = sim::classify_outcome(world_, lifted_height_m_);
    o.outcome = sim::to_string(truth);
    o.success = truth == sim::GraspOutcome::kSuccess;
    const auto& cap = world_.capture();
    o.detail = std::string(trial_finished ? "pipeline finished" : "control node stopped") +
               ", state " + state + "; n_caught " + std::to_string(cap.n_caught) + ", n_slipped " +
               std::to_string(cap.n_slipped);
  }
  o.lift_height_m = world_.film_heights(lifted_height_m_).median_m;
  outcome_pub_.publish(o);
  ROS_INFO("clearbag_sim_node (mujoco): trial outcome %s at t=%.2f s (%s)", o.outcome.c_str(), t,
           o.detail.c_str());
}

// Never faster than max_real_time_factor x real time (slower when the physics is).
void MujocoSim::pace() const {
  if (max_real_time_factor_ <= 0) return;
  const auto due =
      wall0_ +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>((world_.time_s() - start_s_) / max_real_time_factor_));
  std::this_thread::sleep_until(due);
}

void MujocoSim::print_totals() const {
  std::fprintf(stderr,
               "clearbag_sim_node (mujoco): %llu commands, %llu rejected, %llu frames (render %.1f "
               "s wall), sim %.2f s in %.2f s wall%s\n",
               static_cast<unsigned long long>(inbox_.commands),
               static_cast<unsigned long long>(inbox_.bad_commands),
               static_cast<unsigned long long>(frames_), camera_->render_wall_s(),
               world_.time_s() - start_s_,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(),
               lockstep_ ? (", lock-step: " + std::to_string(ack_timeouts_) + " echo and " +
                            std::to_string(cycle_timeouts_) + " cycle timeouts")
                               .c_str()
                         : "");
}

void MujocoSim::run() {
  subscribe();
  advertise();
  ros::AsyncSpinner spinner(1);
  spinner.start();
  start_camera();
  steps_per_cycle_ =
      std::max(1, static_cast<int>(std::lround(kControlPeriodS / world_.timestep_s())));
  start_s_ = next_state_s_ = world_.time_s();
  info_pub_.publish(cr::camera_info_to_message(K_, start_s_, optical_frame_));
  if (lockstep_) wait_for_lockstep_peers();
  wall0_ = std::chrono::steady_clock::now();
  while (ros::ok()) {
    const double t = world_.time_s();
    const ros::Time stamp(t);
    publish_clock(t);
    if (!publish_frame_if_due(t, stamp)) break;
    const Cycle cycle = publish_state_and_wait(t, stamp);
    if (cycle == Cycle::kShutdown) break;
    if (cycle == Cycle::kRetry) continue;  // same step again: its state is re-sent until answered
    std::string state;
    bool trial_finished = false;
    apply_commands(t, cycle == Cycle::kInTime, state, trial_finished);
    report_outcome_if_over(t, trial_finished, state);
    if (!world_.status().unstable) world_.step(steps_per_cycle_);
    sim_now_s_ = world_.time_s();
    pace();
  }
  spinner.stop();
  print_totals();
}

}  // namespace

int run_mujoco_sim(ros::NodeHandle& nh, ros::NodeHandle& pnh, const cr::SimNodeConfig& config) {
  sim::SimConfig wc;
  try {
    wc = world_config(pnh, config);
  } catch (const clearbag::InputError& e) {  // a ConfigError too
    ROS_FATAL("clearbag_sim_node: %s", e.what());
    return 2;
  }
  const std::string cache_dir = param<std::string>(pnh, "cache_dir", "out/sim_cache");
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
      "%.17g], camera_target_W [%.17g, %.17g, %.17g] (the sim camera's X_WC by the same look_at)",
      X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(),
      wc.camera.p_W_target.x(), wc.camera.p_W_target.y(), wc.camera.p_W_target.z());
  if (config.lockstep)
    ROS_INFO(
        "clearbag_sim_node (mujoco): lock-step on: a joint state every %.0f ms step; run the "
        "control node with robot/lockstep true and robot/rate_hz %.0f",
        1e3 * MujocoSim::kControlPeriodS, 1.0 / MujocoSim::kControlPeriodS);
  MujocoSim node(nh, pnh, config, wc, world);
  node.run();
  return 0;
}

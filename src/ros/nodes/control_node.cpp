// clearbag_control_node: grasp proposals and Sawyer joint states in, JointCommand (velocity mode)
// out at a steady rate through the command guard.
//
// It publishes nothing until a start signal (std_msgs/Empty on start_topic) arrives and a joint
// state has been received: the original waited for Enter with a hand on the E-stop. A safe stop
// (zero velocity for stop_hold_s, then silence) follows stale joint states, NaN, a joint outside
// its limits, the stop topic or SIGINT. An E-stop, disable, error or collision reported by the
// robot
// (/robot/state, collision_detection_state) latches a stop too; the node then waits for the robot
// to be enabled and a new start, and begins again from a fresh perception (or, with behaviour
// calibration_views, from the first pose of the list). Parameters: config/ros.yaml (control_node
// section).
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

#include "clearbag/calib/calibration_poses.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/control_behaviour.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/hover_behaviour.hpp"
#include "clearbag/ros/markers.hpp"
#include "clearbag/ros/ros_camera.hpp"
#include "clearbag/ros/ros_robot.hpp"
#include "clearbag/ros/safety_latch.hpp"
#include "clearbag/ros/view_recorder.hpp"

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

enum class State { kWaitingForStart, kRunning, kStopping, kStopped };
const char* state_name(State state) {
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
}

// The calibration views' part of the status: the phase, and once finished why it ended.
void fill_views_status(const cr::CalibrationViewsBehaviour& views,
                       clearbag_msgs::ControlStatus& st) {
  st.phase = cr::to_string(views.phase());
  st.finished = views.finished();
  st.outcome = views.finished() ? cr::to_string(views.phase()) : "running";
  st.abort_message = views.failure();
}

// The node: its configuration, the robot, the behaviour and the robot-state latch, with the
// command loop's state. One instance, driven by main().
class ControlNode {
 public:
  // Throws InputError (a bad configuration, pose list or robot).
  explicit ControlNode(cr::ControlNodeConfig config);
  // One command cycle; false when the node should exit.
  bool cycle();
  // The last status, the robot's final zero, the totals on stderr.
  void shut_down();

 private:
  void make_behaviour();
  void subscribe_robot_state();
  void subscribe_inputs();
  void on_latch(bool latched_now);
  void try_start();
  void run_behaviour();
  void begin_stopping(const cr::RosRobotStats& s);
  bool finish_stopping();
  void report_progress();
  void publish_status();
  void publish_periodically();

  ros::NodeHandle nh_;
  cr::ControlNodeConfig config_;
  clearbag::RobotDescription sawyer_;
  // Homing has its own ratio (home_speed_ratio) of the unscaled limits; the guard caps both.
  clearbag::control::ControllerConfig homing_limits_;
  std::unique_ptr<cr::RosRobot> robot_;
  std::vector<clearbag::JointVector> calibration_poses_;
  std::unique_ptr<cr::RosViewRecorder> recorder_;
  std::unique_ptr<cr::ControlBehaviour> behaviour_;
  cr::PipelineBehaviour* grasp_ = nullptr;          // owned by behaviour_
  cr::CalibrationViewsBehaviour* views_ = nullptr;  // owned by behaviour_
  cr::HoverBehaviour* hover_ = nullptr;             // owned by behaviour_
  bool hover_reported_ = false;
  std::size_t views_reported_ = 0;
  bool views_end_reported_ = false;

  // The robot's own state: any E-stop, disable, error or collision latches (safety_latch.hpp).
  std::mutex latch_mutex_;
  cr::SafetyLatch latch_;
  std::atomic<bool> running_{false};
  std::atomic<bool> start_requested_{false}, stop_requested_{false};
  ProposalInbox inbox_;
  ros::Subscriber robot_state_sub_, collision_sub_, proposals_sub_, start_sub_, stop_sub_;
  ros::Publisher status_pub_, markers_pub_;

  State state_ = State::kWaitingForStart, published_state_ = State::kWaitingForStart;
  std::string stop_reason_;
  bool reported_grasp_ = false;
  std::vector<cr::ProposalSet> arrived_;  // this cycle's proposals messages (reused)
  double last_status_s_ = 0.0;
};

ControlNode::ControlNode(cr::ControlNodeConfig config)
    : config_(std::move(config)),
      sawyer_(clearbag::sawyer_description(config_.cell.tool_length_m)),
      homing_limits_(config_.executor.controller),
      latch_(config_.require_robot_state) {
  // Bring-up speed: the executor's moves are stretched to the guard's velocity scale.
  cr::scale_executor_speeds(config_.executor, config_.robot.guard.velocity_scale);
  if (config_.behaviour == "calibration_views") {
    // The gripper holds the calibration board: it is never commanded, and never calibrated (an
    // Intera calibration opens the fingers).
    config_.robot.intera_gripper.calibrate_on_start = false;
    calibration_poses_ =
        clearbag::calib::read_calibration_poses(config_.calibration_views.pose_file);
    const clearbag::control::ArmModel model(sawyer_);
    if (auto why = clearbag::calib::check_calibration_path(model, config_.cell, std::nullopt,
                                                           calibration_poses_))
      throw clearbag::InputError(config_.calibration_views.pose_file + ": refused: " + *why);
    recorder_ = std::make_unique<cr::RosViewRecorder>(nh_, config_.calibration_views);
  }
  robot_ = std::make_unique<cr::RosRobot>(nh_, config_.robot, sawyer_);
  make_behaviour();
  subscribe_robot_state();
  subscribe_inputs();
  arrived_.reserve(ProposalInbox::kMaxQueued);
  ROS_INFO("clearbag_control_node: behaviour %s, JointCommand at %.0f Hz on %s; waiting for %s",
           behaviour_->name().c_str(), config_.robot.rate_hz, config_.robot.command_topic.c_str(),
           config_.start_topic.c_str());
}

// A fresh behaviour (a new pipeline: new de-noiser, new executor; or the pose list from its first
// pose): at start-up and after a robot-state stop, so a restart never resumes the old target.
void ControlNode::make_behaviour() {
  clearbag::control::HomingConfig homing_config;
  homing_config.gain_1_s = config_.home_gain_1_s;
  homing_config.speed_ratio = config_.home_speed_ratio;
  const clearbag::control::ArmModel model(sawyer_);
  const clearbag::control::HomingController homing(model, sawyer_.q_neutral, homing_config,
                                                   homing_limits_);
  grasp_ = nullptr;
  views_ = nullptr;
  hover_ = nullptr;
  hover_reported_ = false;
  views_reported_ = 0;
  views_end_reported_ = false;
  if (config_.behaviour == "grasp") {
    grasp_ = new cr::PipelineBehaviour(model, config_.pipeline_config(), homing);
    behaviour_.reset(grasp_);
  } else if (config_.behaviour == "calibration_views") {
    views_ =
        new cr::CalibrationViewsBehaviour(model, config_.cell, calibration_poses_,
                                          config_.calibration_views, homing_limits_, *recorder_);
    behaviour_.reset(views_);
  } else if (config_.behaviour == "hover") {
    hover_ = new cr::HoverBehaviour(model, config_.cell, config_.hover,
                                    config_.robot.guard.velocity_scale);
    behaviour_.reset(hover_);
  } else {
    behaviour_ = std::make_unique<cr::HomeBehaviour>(homing);
  }
}

void ControlNode::on_latch(bool latched_now) {
  if (!latched_now) return;
  if (running_) robot_->stop_for_robot_state();  // zero from the next command cycle
  ROS_WARN(
      "clearbag_control_node: robot reports %s: stop latched; enable the robot and send a new "
      "start",
      cr::to_string(latch_.latch_cause()));
}

void ControlNode::subscribe_robot_state() {
  robot_state_sub_ = nh_.subscribe<intera_core_msgs::RobotAssemblyState>(
      config_.robot_state_topic, 10,
      boost::function<void(const intera_core_msgs::RobotAssemblyStateConstPtr&)>(
          [this](const intera_core_msgs::RobotAssemblyStateConstPtr& m) {
            cr::RobotAssembly a;
            a.enabled = m->enabled;
            a.stopped = m->stopped;
            a.error = m->error;
            a.estop_button = m->estop_button;
            a.estop_source = m->estop_source;
            std::lock_guard<std::mutex> lock(latch_mutex_);
            on_latch(latch_.on_robot_state(a));
          }),
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  if (!config_.collision_topic.empty())
    collision_sub_ = nh_.subscribe<intera_core_msgs::CollisionDetectionState>(
        config_.collision_topic, 10,
        boost::function<void(const intera_core_msgs::CollisionDetectionStateConstPtr&)>(
            [this](const intera_core_msgs::CollisionDetectionStateConstPtr& m) {
              std::lock_guard<std::mutex> lock(latch_mutex_);
              on_latch(latch_.on_collision(m->collision_state));
            }));
}

void ControlNode::subscribe_inputs() {
  if (config_.robot.lockstep)
    inbox_.ack = nh_.advertise<std_msgs::Header>(config_.proposals_ack_topic, 10);
  proposals_sub_ = nh_.subscribe<clearbag_msgs::GraspProposalArray>(
      config_.proposals_topic, 2, &ProposalInbox::on_message, &inbox_);
  start_sub_ = nh_.subscribe<std_msgs::Empty>(
      config_.start_topic, 1,
      boost::function<void(const std_msgs::EmptyConstPtr&)>(
          [this](const std_msgs::EmptyConstPtr&) { start_requested_ = true; }));
  stop_sub_ = nh_.subscribe<std_msgs::Empty>(
      config_.stop_topic, 1,
      boost::function<void(const std_msgs::EmptyConstPtr&)>(
          [this](const std_msgs::EmptyConstPtr&) { stop_requested_ = true; }));
  status_pub_ = nh_.advertise<clearbag_msgs::ControlStatus>(config_.status_topic, 5, true);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>(config_.markers_topic, 1);
}

// A start is taken only when the robot reports enabled and clear, the gripper is ready and a
// fresh joint state is in.
void ControlNode::try_start() {
  if (!start_requested_.exchange(false)) return;
  bool robot_ready = false;
  std::string not_ready;
  {
    std::lock_guard<std::mutex> lock(latch_mutex_);
    robot_ready = latch_.request_start();
    if (robot_ready)
      running_ = true;
    else
      not_ready = cr::to_string(latch_.current_cause());
  }
  if (!robot_ready) {
    ROS_WARN("clearbag_control_node: start ignored: the robot reports %s on %s (enable it first)",
             not_ready.c_str(), config_.robot_state_topic.c_str());
  } else if (!robot_->gripper_ready()) {
    running_ = false;
    ROS_WARN(
        "clearbag_control_node: start ignored: the gripper is not ready (calibrating, moving "
        "or in error) on %s",
        config_.robot.intera_gripper.state_topic.c_str());
  } else if (robot_->has_state() &&
             robot_->joint_state_age_s() < config_.robot.guard.joint_state_timeout_s) {
    robot_->enable();
    {
      std::lock_guard<std::mutex> lock(latch_mutex_);
      if (latch_.latched())
        robot_->stop_for_robot_state();  // latched between the check and enable()
    }
    state_ = State::kRunning;
    stop_reason_.clear();
    ROS_INFO("clearbag_control_node: started");
  } else {
    ROS_WARN("clearbag_control_node: start ignored: no fresh joint state on %s",
             config_.robot.joint_state_topic.c_str());
  }
}

void ControlNode::begin_stopping(const cr::RosRobotStats& s) {
  state_ = State::kStopping;
  running_ = false;
  stop_reason_ = cr::to_string(s.status);
  if (s.status == cr::GuardStatus::kStoppedRobotState) {
    std::lock_guard<std::mutex> lock(latch_mutex_);
    stop_reason_ += std::string(": ") + cr::to_string(latch_.latch_cause());
  }
  ROS_WARN("clearbag_control_node: safe stop: %s", stop_reason_.c_str());
  if (grasp_ && !grasp_->pipeline().finished()) {
    // The grasp's run ends here, aborted as "robot stopped", on the last joint state's stamp.
    grasp_->robot_stopped(robot_->read_state().stamp_s);
    if (!reported_grasp_) {
      reported_grasp_ = true;
      log_outcome(*grasp_);
    }
  }
}

void ControlNode::report_progress() {
  if (hover_ && hover_->finished() && !hover_reported_) {
    hover_reported_ = true;
    if (hover_->phase() == cr::HoverPhase::kReached)
      ROS_INFO("clearbag_control_node: hover reached: %s", hover_->report().c_str());
    else
      ROS_ERROR("clearbag_control_node: hover %s: %s", cr::to_string(hover_->phase()),
                hover_->report().c_str());
  }
  if (!views_) return;
  for (; views_reported_ < views_->views_recorded(); ++views_reported_)
    ROS_INFO("clearbag_control_node: calibration view %zu of %zu recorded in %s",
             views_reported_ + 1, views_->poses().size(),
             config_.calibration_views.output_dir.c_str());
  if (views_->finished() && !views_end_reported_) {
    views_end_reported_ = true;
    if (views_->phase() == cr::CalibrationPhase::kDone)
      ROS_INFO("clearbag_control_node: calibration views done: %zu views in %s/views.json",
               views_->views_recorded(), config_.calibration_views.output_dir.c_str());
    else
      ROS_ERROR("clearbag_control_node: calibration views %s: %s", cr::to_string(views_->phase()),
                views_->failure().c_str());
  }
}

// One cycle of the behaviour: only on a cycle of the sim node in lock-step, so time counts its
// steps.
void ControlNode::run_behaviour() {
  if (!robot_->in_cycle()) return;
  const clearbag::JointState js = robot_->read_state();
  inbox_.take(config_.max_proposal_age_s, arrived_);
  const bool was_deciding = grasp_ && !grasp_->pipeline().decided();
  const clearbag::JointVector qdot =
      behaviour_->step(js, arrived_, robot_->control_period_s(), *robot_);
  if (was_deciding && grasp_->pipeline().decided()) log_decision(*grasp_, js.stamp_s);
  if (grasp_ && grasp_->pipeline().finished() && !reported_grasp_) {
    reported_grasp_ = true;
    log_outcome(*grasp_);
  }
  report_progress();
  robot_->set_cycle_trial_finished(grasp_ && grasp_->pipeline().finished());
  robot_->command_joint_velocity(qdot);
}

// Stopping: once the robot is quiet. A stop by the robot's state is a pause (a new behaviour,
// waiting for a new start); any other stop exits when exit_when_stopped. Returns false to exit.
bool ControlNode::finish_stopping() {
  if (!robot_->quiet()) return true;
  if (robot_->stats().status == cr::GuardStatus::kStoppedRobotState && !g_sigint) {
    // The robot stopped itself (E-stop, disable, error, collision): a pause, not an exit. Begin
    // again from nothing: a new behaviour and an empty inbox, after a new start.
    make_behaviour();
    {
      std::lock_guard<std::mutex> lock(inbox_.mutex);
      inbox_.queue.clear();
    }
    reported_grasp_ = false;
    start_requested_ = false;
    state_ = State::kWaitingForStart;
    ROS_INFO(
        "clearbag_control_node: stopped by the robot's state; waiting for the robot to be "
        "enabled and a new start");
    return true;
  }
  state_ = State::kStopped;
  if (config_.exit_when_stopped || g_sigint) {
    ROS_INFO("clearbag_control_node: stopped (%s), exiting", stop_reason_.c_str());
    return false;
  }
  state_ = State::kWaitingForStart;
  return true;
}

bool ControlNode::cycle() {
  robot_->wait_for_next_cycle();  // paces the loop on the command thread (at most 5 periods)
  const bool interrupt = g_sigint || stop_requested_.exchange(false);
  if (state_ == State::kWaitingForStart) {
    if (g_sigint) return false;
    try_start();
  } else if (state_ == State::kRunning) {
    start_requested_ = false;  // a repeated start while running means nothing
    if (interrupt) robot_->request_stop();
    const cr::RosRobotStats s = robot_->stats();
    if (cr::is_stopped(s.status))
      begin_stopping(s);
    else
      run_behaviour();
  } else if (state_ == State::kStopping) {
    if (!finish_stopping()) return false;
  }
  if (state_ == State::kWaitingForStart && g_sigint) return false;
  publish_periodically();
  return true;
}

// The status is latched: published at 10 Hz, at once on every state change (a stop can go from
// kRunning to kStopped in less than 0.1 s) and once more before exiting, so a listener always
// sees the stop reason.
void ControlNode::publish_status() {
  clearbag_msgs::ControlStatus st;
  st.header.stamp = ros::Time::now();
  st.state = state_name(state_);
  st.stop_reason = stop_reason_;
  st.behaviour = behaviour_->name();
  if (grasp_) fill_pipeline_status(*grasp_, st);
  if (views_) fill_views_status(*views_, st);
  if (hover_) {
    st.phase = cr::to_string(hover_->phase());
    st.finished = hover_->finished();
    st.outcome = hover_->finished() ? cr::to_string(hover_->phase()) : "running";
    st.abort_message = hover_->report();
  }
  const cr::RosRobotStats s = robot_->stats();
  st.joint_state_age_s = std::min(robot_->joint_state_age_s(), 1e9);
  st.cycles = s.cycles;
  st.rejected_joint_states = s.states_rejected;
  {
    std::lock_guard<std::mutex> lock(inbox_.mutex);
    st.rejected_proposals = inbox_.rejected;
  }
  status_pub_.publish(st);
}

void ControlNode::publish_periodically() {
  const double now = cr::steady_now_s();
  if (now - last_status_s_ < 0.1 && state_ == published_state_) return;
  last_status_s_ = now;
  published_state_ = state_;
  publish_status();
  if (grasp_ && markers_pub_.getNumSubscribers() > 0)
    markers_pub_.publish(cr::control_markers(grasp_->pipeline().denoiser(), config_.cell, "base",
                                             ros::Time::now().toSec()));
}

void ControlNode::shut_down() {
  publish_status();
  // roscpp sends on its own threads: give the last status a moment to leave before shutdown.
  ros::WallDuration(0.2).sleep();
  robot_->shutdown();
  const cr::RosRobotStats s = robot_->stats();
  std::uint64_t messages, without_pose;
  {
    std::lock_guard<std::mutex> lock(inbox_.mutex);
    messages = inbox_.messages;
    without_pose = inbox_.without_pose;
  }
  std::fprintf(
      stderr,
      "clearbag_control_node: %llu cycles, %llu commands published, %llu late cycles, %llu joint "
      "states rejected; %llu proposals messages, %llu without a pose in W\n",
      static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.published),
      static_cast<unsigned long long>(s.late_cycles),
      static_cast<unsigned long long>(s.states_rejected), static_cast<unsigned long long>(messages),
      static_cast<unsigned long long>(without_pose));
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "clearbag_control_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  // Held for the whole run: roscpp shuts down when its last NodeHandle goes (a log after that is
  // lost).
  ros::NodeHandle pnh("~");
  std::unique_ptr<ControlNode> node;
  try {
    node = std::make_unique<ControlNode>(cr::load_control_node_config(pnh));
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_control_node: %s", e.what());
    return 2;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  while (ros::ok() && node->cycle()) {
  }
  node->shut_down();
  spinner.stop();
  ros::shutdown();
  return 0;
}

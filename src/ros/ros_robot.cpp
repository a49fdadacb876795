#include "clearbag/ros/ros_robot.hpp"

#include <clearbag_msgs/GripperCommand.h>
#include <clearbag_msgs/GripperState.h>
#include <clearbag_msgs/LockstepCycle.h>
#include <intera_core_msgs/IOComponentCommand.h>
#include <intera_core_msgs/IODeviceStatus.h>
#include <intera_core_msgs/JointCommand.h>
#include <pthread.h>
#include <ros/ros.h>
#include <sched.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/intera_gripper.hpp"
#include "clearbag/ros/realtime.hpp"
#include "clearbag/ros/ros_camera.hpp"  // steady_now_s

namespace clearbag::ros {

namespace {
// The robot's clock: ROS time when the node runs on simulated time (/use_sim_time true: the
// MuJoCo sim node's /clock), else the steady wall clock. Joint-state and command ages, the guard
// and the command loop all use it, so a simulation slower than real time is not taken for a
// robot that stopped reporting.
double robot_now_s() {
  return ::ros::Time::isSimTime() ? ::ros::Time::now().toSec() : steady_now_s();
}

// The electric gripper's calibration takes about 2 s (intera_interface waits up to 5 s for it);
// a calibrate that the gripper has not taken up by then is sent again, at most this many times.
constexpr double kCalibrateRetryS = 5.0;
constexpr int kMaxCalibrateTries = 3;
}  // namespace

struct RosRobot::Impl {
  RosRobotConfig config;
  CommandGuard guard;
  ::ros::Subscriber state_sub, gripper_sub;
  double gripper_opening_m = 0.0, gripper_force_n = 0.0;
  bool gripper_ready = false;  // intera: ready as intera_interface means it
  // intera electric: `calibrate` goes out when the gripper reports itself uncalibrated and idle,
  // and again after kCalibrateRetryS while it still does: a command published before the gripper's
  // subscriber connected is lost (ROS publishers drop it), and the gripper then never calibrates.
  int calibrate_tries = 0;
  double calibrate_sent_s = -std::numeric_limits<double>::infinity();
  std::optional<GripperCommand> last_gripper;  // caller's thread only
  double last_gripper_s = 0.0;
  ::ros::Publisher command_pub, gripper_pub, cycle_pub, timeout_pub;

  mutable std::mutex mutex;
  std::condition_variable cycle_done;
  std::optional<JointState> state;
  double state_received_s = -std::numeric_limits<double>::infinity();
  std::optional<JointVector> command;
  double command_received_s = 0.0;
  bool enabled = false, stop_requested = false, robot_stopped = false, quit = false, quiet = false;
  std::uint64_t cycle_counter = 0;  // counts all cycles (waiters wake on change)
  RosRobotStats stats;
  std::thread thread;
  // Lock-step (config.lockstep): cycles are the sim node's joint states, by stamp.
  std::condition_variable state_arrived;
  double gripper_stamp_s = -std::numeric_limits<double>::infinity();
  double gripper_time_s = 0.0;  // its exact time (GripperState.time_s)
  double opened_s = -std::numeric_limits<double>::infinity();  // stamp of the newest cycle opened
  double cycle_s = 0.0;                                        // stamp of the open cycle
  bool cycle_open = false;
  std::optional<GripperCommand> cycle_gripper;  // commanded during the open cycle
  bool cycle_trial_finished = false;

  Impl(const RosRobotConfig& c, const clearbag::RobotDescription& robot)
      : config(c),
        guard(c.guard, robot.lower_limits(), robot.upper_limits(), robot.velocity_limits()) {}

  void on_state(const sensor_msgs::JointStateConstPtr& msg) {
    JointStateError error;
    auto s = joint_state_from_message(*msg, &error);
    std::lock_guard<std::mutex> lock(mutex);
    if (!s) {
      ++stats.states_rejected;
      ROS_WARN_THROTTLE(1.0, "clearbag: rejected joint state on %s: %s",
                        config.joint_state_topic.c_str(), to_string(error));
      return;
    }
    ++stats.states_received;
    s->gripper_opening_m = gripper_opening_m;
    s->gripper_force_n = gripper_force_n;
    state = s;
    state_received_s = robot_now_s();
    state_arrived.notify_all();
  }

  // The guard on the newest command at now_s (caller holds the mutex): counts the cycle.
  GuardOutput guard_cycle(double now_s) {
    ++cycle_counter;
    if (!enabled) return {};
    GuardInput in;
    in.now_s = now_s;
    in.state = state;
    in.state_received_s = state_received_s;
    in.qdot_rad_s = command;
    in.command_received_s = command_received_s;
    in.stop_requested = stop_requested;
    in.robot_stopped = robot_stopped;
    const GuardOutput out = guard.step(in);
    ++stats.cycles;
    stats.status = out.status;
    quiet = !out.publish;
    if (out.publish) ++stats.published;
    return out;
  }

  // Lock-step: a cycle is open for the newest joint state (and the gripper state of the same
  // stamp, which the sim node publishes with it) once per stamp; enable() opens the current one
  // again. Caller holds the mutex.
  bool lockstep_ready() const {
    return state && state->stamp_s > opened_s &&
           (config.gripper != "clearbag" || gripper_stamp_s >= state->stamp_s);
  }
  // Lock-step: the open cycle's command through the guard, stamped with the cycle's state, then
  // its LockstepCycle (gripper command, trial finished) on the cycle topic.
  void lockstep_publish(double cycle_s) {
    GuardOutput out;
    clearbag_msgs::LockstepCycle c;
    {
      std::lock_guard<std::mutex> lock(mutex);
      out = guard_cycle(std::max(robot_now_s(), cycle_s));
      c.header.stamp = ::ros::Time(cycle_s);
      c.gripper_commanded = cycle_gripper.has_value();
      if (cycle_gripper) {
        c.gripper_opening_m = cycle_gripper->opening_m;
        c.gripper_max_force_n = cycle_gripper->max_force_n;
      }
      c.trial_finished = cycle_trial_finished;
      cycle_gripper.reset();
    }
    if (enabled && out.publish) {
      command_pub.publish(velocity_command_message(out.qdot_rad_s, cycle_s));
      cycle_pub.publish(c);
    }
    cycle_done.notify_all();
  }

  // One command cycle: guard the newest command and publish it.
  void cycle() {
    GuardOutput out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      out = guard_cycle(robot_now_s());
    }
    if (enabled && out.publish)
      command_pub.publish(velocity_command_message(out.qdot_rad_s, ::ros::Time::now().toSec()));
    cycle_done.notify_all();
  }

  static constexpr int kMaxCatchUp = 5;  // cycles

  // Simulated time: one cycle per period of ROS time (from /clock); nothing happens while the
  // clock stands still (a paused simulation), and there is no catch-up burst.
  void run_sim_time() {
    const double period_s = 1.0 / config.rate_hz;
    double next_s = 0.0;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (quit) break;
      }
      const double now = ::ros::Time::now().toSec();
      if (now <= 0.0) {  // no /clock yet
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (next_s == 0.0 || now > next_s + 5 * period_s)
        next_s = now;  // start, or a jump of the clock
      if (now + 1e-9 < next_s) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      cycle();
      next_s += period_s;
    }
  }

  void run() {
    if (::ros::Time::isSimTime()) return run_sim_time();
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<clock::duration>(
        std::chrono::duration<double>(1.0 / config.rate_hz));
    auto next = clock::now() + period;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (quit) break;
      }
      std::this_thread::sleep_until(next);
      cycle();
      next += period;
      const auto now = clock::now();
      if (now > next) {
        // Late (the machine was busy): catch up on up to kMaxCatchUp missed cycles, so the mean
        // rate holds; further behind than that, resynchronise rather than send a long burst.
        std::lock_guard<std::mutex> lock(mutex);
        if (enabled) ++stats.late_cycles;
        if (now > next + kMaxCatchUp * period) next = now + period;
      }
    }
  }
};

RosRobot::RosRobot(::ros::NodeHandle nh, RosRobotConfig config,
                   const clearbag::RobotDescription& robot)
    : config_(std::move(config)) {
  config_.validate();
  impl_ = std::make_unique<Impl>(config_, robot);
  Impl& m = *impl_;
  if (config_.lockstep && !::ros::Time::isSimTime())
    throw ConfigError(
        "robot.lockstep: needs /use_sim_time true (lock-step is for the simulation only)");
  if (config_.lockstep && config_.gripper != "clearbag")
    throw ConfigError("robot.lockstep: needs robot.gripper clearbag (the sim node's gripper)");
  // Dry run: every output to the robot goes to a shadow topic under dry_run_prefix.
  const std::string out = config_.dry_run_prefix + "/";
  const std::string command_topic = config_.dry_run ? out + "joint_command" : config_.command_topic;
  const std::string timeout_topic =
      config_.dry_run ? out + "joint_command_timeout" : config_.command_timeout_topic;
  const std::string gripper_topic = config_.dry_run ? out + "gripper_command"
                                    : config_.gripper == "intera"
                                        ? config_.intera_gripper.command_topic
                                        : config_.gripper_command_topic;
  m.command_pub = nh.advertise<intera_core_msgs::JointCommand>(command_topic, 10);
  // The robot's command timeout, explicitly and latched, as Limb.set_command_timeout.
  m.timeout_pub = nh.advertise<std_msgs::Float64>(timeout_topic, 1, true);
  std_msgs::Float64 timeout;
  timeout.data = config_.joint_command_timeout_s;
  m.timeout_pub.publish(timeout);
  if (config_.lockstep)
    m.cycle_pub = nh.advertise<clearbag_msgs::LockstepCycle>(config_.lockstep_cycle_topic, 10);
  if (config_.gripper == "intera")
    m.gripper_pub = nh.advertise<intera_core_msgs::IOComponentCommand>(gripper_topic, 10);
  else
    m.gripper_pub = nh.advertise<clearbag_msgs::GripperCommand>(gripper_topic, 10, true);
  m.state_sub = nh.subscribe<sensor_msgs::JointState>(
      config_.joint_state_topic, 10,
      boost::function<void(const sensor_msgs::JointStateConstPtr&)>(
          [this](const sensor_msgs::JointStateConstPtr& msg) { impl_->on_state(msg); }),
      ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay());
  auto set_gripper = [this](double opening_m, double force_n) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->gripper_opening_m = opening_m;
    impl_->gripper_force_n = force_n;
    if (impl_->state) {
      impl_->state->gripper_opening_m = opening_m;
      impl_->state->gripper_force_n = force_n;
    }
  };
  if (config_.gripper == "intera") {
    m.gripper_sub = nh.subscribe<intera_core_msgs::IODeviceStatus>(
        config_.intera_gripper.state_topic, 10,
        boost::function<void(const intera_core_msgs::IODeviceStatusConstPtr&)>(
            [this, set_gripper](const intera_core_msgs::IODeviceStatusConstPtr& msg) {
              const auto r = intera_gripper_reading(*msg);
              if (!r) {
                ROS_WARN_THROTTLE(1.0,
                                  "clearbag: rejected gripper state on %s (malformed signal data)",
                                  config_.intera_gripper.state_topic.c_str());
                return;
              }
              double opening, force;
              bool calibrate = false;
              {
                std::lock_guard<std::mutex> lock(impl_->mutex);
                opening = r->opening_m.value_or(impl_->gripper_opening_m);
                force = r->force_n.value_or(impl_->gripper_force_n);
                impl_->gripper_ready = r->ready;
                // As intera_interface: calibrate before the first move. Retried while the gripper
                // still reports uncalibrated and idle (the first command may have found no
                // subscriber); a gripper that is moving is calibrating and is left alone.
                const double now_s = robot_now_s();
                calibrate = config_.intera_gripper.device == "electric" &&
                            config_.intera_gripper.calibrate_on_start && r->is_calibrated &&
                            !*r->is_calibrated && !r->is_moving.value_or(false) &&
                            impl_->calibrate_tries < kMaxCalibrateTries &&
                            now_s - impl_->calibrate_sent_s >= kCalibrateRetryS &&
                            impl_->gripper_pub.getNumSubscribers() > 0;
                if (calibrate) {
                  ++impl_->calibrate_tries;
                  impl_->calibrate_sent_s = now_s;
                }
              }
              if (calibrate) {
                ROS_INFO("clearbag: the gripper reports is_calibrated false: calibrating");
                impl_->gripper_pub.publish(
                    intera_gripper_calibrate_command(::ros::Time::now().toSec()));
              }
              set_gripper(opening, force);
            }));
  } else {
    m.gripper_sub = nh.subscribe<clearbag_msgs::GripperState>(
        config_.gripper_state_topic, 10,
        boost::function<void(const clearbag_msgs::GripperStateConstPtr&)>(
            [this, set_gripper](const clearbag_msgs::GripperStateConstPtr& msg) {
              if (!std::isfinite(msg->opening_m) || !std::isfinite(msg->force_n)) return;
              set_gripper(msg->opening_m, msg->force_n);
              std::lock_guard<std::mutex> lock(impl_->mutex);
              impl_->gripper_stamp_s = msg->header.stamp.toSec();
              impl_->gripper_time_s = msg->time_s;
              impl_->state_arrived.notify_all();
            }),
        ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay());
  }
  if (config_.lockstep) return;  // no command thread: wait_for_next_cycle() publishes each cycle
  m.thread = std::thread([this] { impl_->run(); });
  const RealtimeResult rt = make_realtime(m.thread, config_.realtime_priority);
  if (!rt.error.empty())
    ROS_WARN(
        "clearbag: JointCommand thread: %s; running without it: gaps may appear on a busy machine "
        "(docs/robot.md, \"Real-time priority\")",
        rt.error.c_str());
}

RosRobot::~RosRobot() { shutdown(); }

void RosRobot::shutdown() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (m.quit) return;
    m.stop_requested = true;
  }
  // Let the guard send its zero command (one cycle) before the thread ends.
  if (config_.lockstep) {
    // No thread: answer the open cycle (the sim node is waiting for it) with the stop's zero.
    std::unique_lock<std::mutex> lock(m.mutex);
    const bool open = m.cycle_open;
    m.cycle_open = false;
    const double cycle_s = m.cycle_s;
    lock.unlock();
    if (open) m.lockstep_publish(cycle_s);
    lock.lock();
    m.quit = true;
  }
  if (!config_.lockstep) {
    std::unique_lock<std::mutex> lock(m.mutex);
    const auto c0 = m.cycle_counter;
    const auto timeout =
        ::ros::Time::isSimTime() ? std::chrono::milliseconds(1000) : std::chrono::milliseconds(100);
    m.cycle_done.wait_for(lock, timeout, [&] { return m.cycle_counter > c0 + 1; });
    m.quit = true;
  }
  m.cycle_done.notify_all();
  if (m.thread.joinable()) m.thread.join();
  m.state_sub.shutdown();
  m.gripper_sub.shutdown();
}

JointState RosRobot::read_state() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->state.value_or(JointState{});
}

void RosRobot::command_joint_velocity(const JointVector& qdot_rad_s) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->command = qdot_rad_s;
  impl_->command_received_s = robot_now_s();
}

void RosRobot::command_gripper(const GripperCommand& command) {
  Impl& m = *impl_;
  const double now = steady_now_s();
  if (m.last_gripper && m.last_gripper->opening_m == command.opening_m &&
      m.last_gripper->max_force_n == command.max_force_n && now - m.last_gripper_s < 1.0)
    return;
  if (config_.lockstep) {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.cycle_gripper = command;
  }
  m.last_gripper = command;
  m.last_gripper_s = now;
  if (config_.gripper == "intera") {
    if (const auto msg =
            intera_gripper_command(command, ::ros::Time::now().toSec(), config_.intera_gripper))
      m.gripper_pub.publish(*msg);
    return;
  }
  m.gripper_pub.publish(gripper_command_to_message(command, ::ros::Time::now().toSec()));
}

bool RosRobot::wait_for_next_cycle() {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  if (config_.lockstep) {
    // Close the open cycle (publish its command), then wait for the next joint state.
    if (m.cycle_open) {
      m.cycle_open = false;
      const double cycle_s = m.cycle_s;
      lock.unlock();
      m.lockstep_publish(cycle_s);
      lock.lock();
    }
    m.state_arrived.wait_for(lock, std::chrono::seconds(1),
                             [&] { return m.quit || m.lockstep_ready(); });
    if (!m.quit && m.lockstep_ready()) {
      // The sim node's exact time of this state, when its gripper state carries it: the
      // executor's clock is then the sim trial's to the last bit.
      if (m.gripper_stamp_s == m.state->stamp_s &&
          std::abs(m.gripper_time_s - m.state->stamp_s) < 1e-6)
        m.state->stamp_s = m.gripper_time_s;
      m.opened_s = m.cycle_s = m.state->stamp_s;
      m.cycle_open = true;
    }
    return !m.quit && !m.guard.stopped() && ::ros::ok();
  }
  const auto c0 = m.cycle_counter;
  // Wall time: never longer than 5 periods. Simulated time: until the next cycle of the clock
  // (the behaviour must not run ahead of a simulation slower than real time).
  const auto timeout = ::ros::Time::isSimTime()
                           ? std::chrono::duration<double>(1.0)
                           : std::chrono::duration<double>(5.0 / config_.rate_hz);
  m.cycle_done.wait_for(lock, timeout, [&] { return m.cycle_counter != c0 || m.quit; });
  return !m.quit && !m.guard.stopped() && ::ros::ok();
}

void RosRobot::enable() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->guard.reset();
  impl_->stop_requested = false;
  impl_->robot_stopped = false;
  impl_->quiet = false;
  impl_->command.reset();
  impl_->enabled = true;
  // Lock-step: a cycle opened before the start is not answered; the current state opens the
  // first cycle again, now for the behaviour.
  impl_->cycle_open = false;
  impl_->opened_s = -std::numeric_limits<double>::infinity();
}

bool RosRobot::in_cycle() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return !config_.lockstep || impl_->cycle_open;
}

void RosRobot::set_cycle_trial_finished(bool finished) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->cycle_trial_finished = finished;
}

void RosRobot::stop_for_robot_state() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->robot_stopped = true;
}

void RosRobot::request_stop() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->stop_requested = true;
}

bool RosRobot::gripper_ready() const {
  if (config_.gripper != "intera") return true;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->gripper_ready;
}

bool RosRobot::has_state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->state.has_value();
}

double RosRobot::joint_state_age_s() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return robot_now_s() - impl_->state_received_s;
}

bool RosRobot::quiet() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->quiet;
}

RosRobotStats RosRobot::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace clearbag::ros

#pragma once
/// A clearbag::Robot that is a Sawyer behind ROS 1 (or anything speaking its topics: the sim node).
///
/// Reads /robot/joint_states (by joint name) and publishes intera_core_msgs/JointCommand in
/// velocity mode on /robot/limb/right/joint_command from its own thread at a steady rate_hz, so a
/// controller that stalls for a moment never opens a command gap: the thread then sends zero
/// velocity. Every published command passes the CommandGuard (finite, within the velocity limits,
/// safe stop on stale states / NaN / limit violations / stop requests). Nothing is published
/// before enable(): until then the robot keeps its own position hold.

#include <ros/node_handle.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "clearbag/core/robot.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/command_guard.hpp"
#include "clearbag/ros/ros_config.hpp"

namespace clearbag::ros {

/// Counters and the latest guard status.
struct RosRobotStats {
  std::uint64_t cycles = 0;           ///< command thread cycles since enable()
  std::uint64_t published = 0;        ///< JointCommand messages sent
  std::uint64_t states_received = 0;  ///< joint state messages accepted
  std::uint64_t states_rejected =
      0;                          ///< joint state messages rejected (NaN, missing joints, sizes)
  std::uint64_t late_cycles = 0;  ///< cycles that started late (caught up on, up to 5 periods)
  GuardStatus status = GuardStatus::kNoCommand;  ///< of the latest cycle
};

/// Time: with /use_sim_time true (a simulation publishing /clock) every time here (state and
/// command ages, the guard's timeouts, the command rate) is ROS time, one cycle per period of
/// simulated time; otherwise the steady wall clock.
class RosRobot final : public Robot {
 public:
  /// Subscribes and advertises on nh; starts the command thread (idle until enable()). The
  /// description supplies the joint limits. Throws ConfigError for a bad config.
  RosRobot(::ros::NodeHandle nh, RosRobotConfig config, const clearbag::RobotDescription& robot);
  ~RosRobot() override;  ///< stops the thread (after a final zero command when enabled)

  /// The newest accepted joint state (zeros with stamp 0 before the first one), with the gripper
  /// opening and force of the newest clearbag_msgs/GripperState on gripper_state_topic (gripper
  /// "clearbag") or intera_core_msgs/IODeviceStatus on intera_gripper.state_topic ("intera").
  JointState read_state() override;
  /// Stores the command; the thread publishes it (guarded) until a newer one or command_timeout_s.
  void command_joint_velocity(const JointVector& qdot_rad_s) override;
  /// Publishes a clearbag_msgs/GripperCommand on gripper_command_topic (latched), or with gripper
  /// "intera" an IOComponentCommand on intera_gripper.command_topic, when it differs from the last
  /// one sent, or once a second. A NaN opening is never sent.
  void command_gripper(const GripperCommand& command) override;
  /// Waits for the command thread's next cycle (at most 5 periods of wall time; on simulated time
  /// until the clock has advanced one period). Lock-step: publishes the open cycle's command (and
  /// its LockstepCycle), then waits (at most 1 s of wall time) for the next joint state, whose
  /// stamp opens the next cycle. False once the guard has stopped, after shutdown(), or when ROS
  /// is shutting down.
  bool wait_for_next_cycle() override;
  double control_period_s() const override { return 1.0 / config_.rate_hz; }
  std::string name() const override { return "sawyer-ros"; }

  /// Starts publishing (clears a previous stop latch).
  void enable();
  /// False only in lock-step when the last wait_for_next_cycle() ended without a new joint state
  /// (its 1 s timeout): there is no cycle to compute, and a command now would never be sent.
  bool in_cycle() const;
  /// Lock-step: whether the grasp pipeline's run has ended (its outcome report), sent with the
  /// cycle's LockstepCycle; the sim node judges the trial on the first cycle that says so.
  void set_cycle_trial_finished(bool finished);
  /// Latches a safe stop: zero velocity for stop_hold_s, then silence.
  /// Latches a stop because the robot reported an E-stop, disable, error or collision
  /// (GuardStatus::kStoppedRobotState): zero velocity from the next cycle, then silence, until
  /// enable(). Safe from any thread.
  /// gripper "intera": the newest IODeviceStatus says ready (calibrated, no error, not moving;
  /// an uncalibrated, idle electric gripper is sent `calibrate` when calibrate_on_start, again
  /// after 5 s while it stays uncalibrated, at most 3 times); other
  /// grippers: true.
  bool gripper_ready() const;
  void stop_for_robot_state();
  void request_stop();
  /// Ends the command thread (a final zero command first when enabled and not yet quiet).
  void shutdown();
  /// True after the first accepted joint state.
  bool has_state() const;
  /// Seconds since the newest accepted joint state arrived (infinity before the first), on the
  /// robot's clock (see the class comment).
  double joint_state_age_s() const;
  /// True when the guard has stopped and its hold is over (nothing more will be published).
  bool quiet() const;
  RosRobotStats stats() const;
  const RosRobotConfig& config() const { return config_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RosRobotConfig config_;
};

}  // namespace clearbag::ros

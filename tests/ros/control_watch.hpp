#pragma once
// What a ROS test sees of the grasp graph from outside, as a user's tools would: the joint
// commands the control node sends the robot and the joint states the robot (the Sawyer stand-in)
// reports, time-stamped; the control node's status and each change of its phase; the gripper's IO
// commands; the robot's /robot/state; and the publishers a user has (start, the stand-in's E-stop,
// enable).
#include <clearbag_msgs/ControlStatus.h>
#include <ros/ros.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

#include "clearbag/core/robot.hpp"

namespace clearbag::rostest {

struct ControlWatch {
  struct Command {
    double t_s;
    JointVector v;  ///< joint velocities [rad/s]
  };
  struct State {
    double t_s;
    JointVector q;  ///< joint positions [rad]
  };
  std::mutex mutex;
  std::vector<Command> commands;
  std::vector<State> states;
  clearbag_msgs::ControlStatus status;
  std::vector<std::string> phases;           ///< each change of phase, in order
  std::vector<std::string> gripper_signals;  ///< each IO command's signal names, in order
  bool robot_enabled = false;                ///< the stand-in's /robot/state: enabled, not stopped
  ::ros::Subscriber command_sub, state_sub, status_sub, robot_state_sub, gripper_sub;
  ::ros::Publisher start, estop, enable;

  explicit ControlWatch(::ros::NodeHandle& nh);

  /// f(*this) under the lock; its result.
  template <class F>
  auto with(F f) {
    std::lock_guard<std::mutex> lock(mutex);
    return f(*this);
  }
  /// Whether the phase has been entered since the phases were last cleared.
  bool saw_phase(const std::string& phase) {
    return with([&](ControlWatch& w) {
      return std::find(w.phases.begin(), w.phases.end(), phase) != w.phases.end();
    });
  }
  /// Within timeout_s: the control node subscribes to start (and the stand-in to the E-stop when
  /// `estop_too`), and a joint state and a status have arrived.
  bool connected(double timeout_s, bool estop_too = false);
  /// Publishes start until the control node has left waiting_for_start (within timeout_s).
  bool send_start(double timeout_s);
  /// The last status.
  clearbag_msgs::ControlStatus last() {
    return with([](ControlWatch& w) { return w.status; });
  }
};

}  // namespace clearbag::rostest

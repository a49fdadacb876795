// The grasp graph seen from outside (control_watch.hpp).
#include "control_watch.hpp"

#include <intera_core_msgs/IOComponentCommand.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Empty.h>

#include <nlohmann/json.hpp>

#include "clearbag/ros/conversions.hpp"
#include "ros_graph.hpp"

namespace clearbag::rostest {

namespace cr = clearbag::ros;

ControlWatch::ControlWatch(::ros::NodeHandle& nh) {
  // Commands without Nagle's delay: tests time the zero command after an E-stop.
  command_sub = nh.subscribe<intera_core_msgs::JointCommand>(
      "/robot/limb/right/joint_command", 200,
      boost::function<void(const intera_core_msgs::JointCommandConstPtr&)>(
          [this](const intera_core_msgs::JointCommandConstPtr& m) {
            const auto v = cr::velocity_from_command(*m);
            std::lock_guard<std::mutex> lock(mutex);
            if (v) commands.push_back({now_s(), *v});
          }),
      ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay());
  state_sub = nh.subscribe<sensor_msgs::JointState>(
      "/robot/joint_states", 200,
      boost::function<void(const sensor_msgs::JointStateConstPtr&)>(
          [this](const sensor_msgs::JointStateConstPtr& m) {
            const auto s = cr::joint_state_from_message(*m);
            std::lock_guard<std::mutex> lock(mutex);
            if (s) states.push_back({now_s(), s->q_rad});
          }));
  status_sub = nh.subscribe<clearbag_msgs::ControlStatus>(
      "/clearbag/control_status", 20,
      boost::function<void(const clearbag_msgs::ControlStatusConstPtr&)>(
          [this](const clearbag_msgs::ControlStatusConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            status = *m;
            if (!m->phase.empty() && (phases.empty() || phases.back() != m->phase))
              phases.push_back(m->phase);
          }));
  robot_state_sub = nh.subscribe<intera_core_msgs::RobotAssemblyState>(
      "/robot/state", 10,
      boost::function<void(const intera_core_msgs::RobotAssemblyStateConstPtr&)>(
          [this](const intera_core_msgs::RobotAssemblyStateConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            robot_enabled = m->enabled && !m->stopped;
          }));
  gripper_sub = nh.subscribe<intera_core_msgs::IOComponentCommand>(
      "/io/end_effector/right_gripper/command", 50,
      boost::function<void(const intera_core_msgs::IOComponentCommandConstPtr&)>(
          [this](const intera_core_msgs::IOComponentCommandConstPtr& m) {
            const auto args = nlohmann::json::parse(m->args, nullptr, false);
            std::lock_guard<std::mutex> lock(mutex);
            if (args.is_object() && args.contains("signals"))
              for (auto it = args["signals"].begin(); it != args["signals"].end(); ++it)
                gripper_signals.push_back(it.key());
          }));
  start = nh.advertise<std_msgs::Empty>("/clearbag/start", 1);
  estop = nh.advertise<std_msgs::Bool>("/clearbag/sim/estop", 1);
  enable = nh.advertise<std_msgs::Bool>("/robot/set_super_enable", 1);
}

bool ControlWatch::connected(double timeout_s, bool estop_too) {
  return wait_until(
      [&] {
        return start.getNumSubscribers() > 0 && (!estop_too || estop.getNumSubscribers() > 0) &&
               with([](ControlWatch& w) { return !w.states.empty() && !w.status.state.empty(); });
      },
      timeout_s);
}

bool ControlWatch::send_start(double timeout_s) {
  return wait_until(
      [&] {
        start.publish(std_msgs::Empty());
        return wait_until(
            [&] { return with([](ControlWatch& w) { return w.status.state == "running"; }); }, 0.2);
      },
      timeout_s);
}

}  // namespace clearbag::rostest

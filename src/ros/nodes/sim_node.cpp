// clearbag_sim_node: a simulated robot and camera for the ROS graph. Parameter `world`:
// `mujoco` (nodes/mujoco_sim.cpp: the MuJoCo world of module sim on simulated time, with ground
// truth trial outcomes; built when module sim is) or `kinematic` (the default, below).
//
// world: kinematic: a kinematic Sawyer that
// integrates the JointCommand velocities it receives (clamped to the joint limits, stopped when
// commands stop for command_timeout_s, as the real robot does) and publishes /robot/joint_states
// at joint_state_rate_hz, a gripper that follows its commands at 0.1 m/s, and the synthetic
// RGB-D camera at camera_rate_hz (colour bgr8, depth 16UC1 mm, camera_info). It has no bag
// physics, so it reports no trial outcome. Parameters: config/ros.yaml (sim_node section).
#include <clearbag_msgs/GripperCommand.h>
#include <clearbag_msgs/GripperState.h>
#include <intera_core_msgs/IOComponentCommand.h>
#include <intera_core_msgs/IODeviceStatus.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <pthread.h>
#include <ros/ros.h>
#include <sched.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/ros_camera.hpp"
#include "clearbag/ros/synthetic_camera.hpp"

namespace cr = clearbag::ros;
using clearbag::JointVector;

#ifdef CLEARBAG_ROS_HAVE_SIM
int run_mujoco_sim(ros::NodeHandle& nh, ros::NodeHandle& pnh,
                   const clearbag::ros::SimNodeConfig& config);
#endif

namespace {
struct SimRobot {
  std::mutex mutex;
  JointVector q, qdot_cmd = JointVector::Zero();
  double command_received_s = -1e9;
  double opening_m = 0.042, opening_target_m = 0.042;
  std::uint64_t commands = 0, bad_commands = 0;
  // The robot's state as Sawyer reports it on /robot/state: enabled at start; an E-stop (the
  // test's /clearbag/sim/estop) disables the motors and stops the arm; after the button is
  // released the robot stays disabled until /robot/set_super_enable true.
  bool enabled = true, stopped = false;
  std::uint8_t estop_button = intera_core_msgs::RobotAssemblyState::ESTOP_BUTTON_UNPRESSED;
  double command_timeout_s =
      0.2;  // Sawyer's default; the controller's joint_command_timeout sets it

  void on_enable(const std_msgs::BoolConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    enabled = msg->data && !stopped;
  }
  void on_estop(const std_msgs::BoolConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    using S = intera_core_msgs::RobotAssemblyState;
    if (msg->data) {
      stopped = true;
      enabled = false;
      estop_button = S::ESTOP_BUTTON_PRESSED;
    } else if (stopped) {
      stopped = false;
      estop_button = S::ESTOP_BUTTON_RELEASED;
    }
  }
  void on_timeout(const std_msgs::Float64ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    if (std::isfinite(msg->data) && msg->data > 0) command_timeout_s = msg->data;
  }
  // robot/gripper intera: Rethink's electric gripper on Intera's IO topics. It starts uncalibrated
  // (initial parameter gripper_calibrated), ignores position commands until calibrated, and a
  // `calibrate` takes calibrate_s, moving, as the real one does.
  bool gripper_calibrated = false;
  double calibrate_until_s = -1.0;
  std::uint64_t calibrations = 0, positions_before_calibration = 0;
  // Calibrate commands the gripper does not take up (initial parameter gripper_lost_calibrations):
  // a command lost on the way, as one published before the gripper's subscriber connected is.
  int lost_calibrations = 0;
  static constexpr double kCalibrateS = 1.0;

  void on_io_command(const intera_core_msgs::IOComponentCommandConstPtr& msg) {
    if (msg->op != "set") return;
    const nlohmann::json args =
        nlohmann::json::parse(msg->args, nullptr, /*allow_exceptions=*/false);
    if (!args.is_object() || !args.contains("signals") || !args["signals"].is_object()) return;
    const auto& sig = args["signals"];
    std::lock_guard<std::mutex> lock(mutex);
    if (sig.contains("calibrate")) {
      ++calibrations;
      if (lost_calibrations > 0)
        --lost_calibrations;
      else
        calibrate_until_s = cr::steady_now_s() + kCalibrateS;
    }
    if (sig.contains("position_m")) {
      const auto& d = sig["position_m"]["data"];
      if (!gripper_calibrated) {
        ++positions_before_calibration;
      } else if (d.is_array() && !d.empty() && d[0].is_number() &&
                 std::isfinite(d[0].get<double>())) {
        opening_target_m = std::clamp(d[0].get<double>(), 0.0, 0.041667);
      }
    }
  }
  // The gripper's IODeviceStatus, as intera publishes it: tag ready, one signal per value.
  intera_core_msgs::IODeviceStatus io_status() {
    std::lock_guard<std::mutex> lock(mutex);
    const double now = cr::steady_now_s();
    if (calibrate_until_s > 0 && now >= calibrate_until_s) {
      gripper_calibrated = true;
      calibrate_until_s = -1.0;
    }
    const bool calibrating = calibrate_until_s > 0;
    intera_core_msgs::IODeviceStatus m;
    m.time = ros::Time::now();
    m.device.name = "right_gripper";
    m.device.status.tag = intera_core_msgs::IOStatus::READY;
    auto add = [&](const std::string& name, const std::string& type, const std::string& data) {
      intera_core_msgs::IODataStatus d;
      d.name = name;
      d.format = "{\"role\":\"output\",\"type\":\"" + type + "\"}";
      d.data = "[" + data + "]";
      d.status.tag = intera_core_msgs::IOStatus::READY;
      m.signals.push_back(d);
    };
    auto b = [](bool v) { return std::string(v ? "true" : "false"); };
    add("position_response_m", "float", std::to_string(opening_m));
    add("force_response_n", "float", "0.0");
    add("is_calibrated", "bool", b(gripper_calibrated));
    add("is_moving", "bool", b(calibrating || std::abs(opening_target_m - opening_m) > 1e-4));
    add("has_error", "bool", b(false));
    add("is_gripping", "bool", b(false));
    return m;
  }

  intera_core_msgs::RobotAssemblyState assembly_state() {
    std::lock_guard<std::mutex> lock(mutex);
    intera_core_msgs::RobotAssemblyState m;
    m.homed = true;
    m.enabled = enabled;
    m.ready = enabled;
    m.stopped = stopped;
    m.estop_button = estop_button;
    m.estop_source = stopped ? intera_core_msgs::RobotAssemblyState::ESTOP_SOURCE_USER
                             : intera_core_msgs::RobotAssemblyState::ESTOP_SOURCE_NONE;
    return m;
  }

  void on_command(const intera_core_msgs::JointCommandConstPtr& msg) {
    auto qdot = cr::velocity_from_command(*msg);
    std::lock_guard<std::mutex> lock(mutex);
    if (!qdot) {
      ++bad_commands;
      return;
    }
    ++commands;
    qdot_cmd = *qdot;
    command_received_s = cr::steady_now_s();
  }
  void on_gripper(const clearbag_msgs::GripperCommandConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    if (std::isfinite(msg->opening_m)) opening_target_m = std::clamp(msg->opening_m, 0.0, 0.042);
  }
};

template <class F>
void run_at(double rate_hz, F&& f) {
  using clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = clock::now();
  while (ros::ok()) {
    f();
    next += period;
    if (clock::now() > next + period) next = clock::now();
    std::this_thread::sleep_until(next);
  }
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "clearbag_sim_node");
  ros::NodeHandle nh, pnh("~");
  cr::SimNodeConfig config;
  try {
    config = cr::load_sim_node_config(pnh);
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_sim_node: %s", e.what());
    return 2;
  }
  std::string world = "kinematic";
  pnh.param<std::string>("world", world, world);
  if (world == "mujoco") {
#ifdef CLEARBAG_ROS_HAVE_SIM
    return run_mujoco_sim(nh, pnh, config);
#else
    ROS_FATAL(
        "clearbag_sim_node: world: mujoco needs module sim (build with -DCLEARBAG_WITH_SIM=ON)");
    return 2;
#endif
  }
  if (world != "kinematic") {
    ROS_FATAL("clearbag_sim_node: world: expected kinematic or mujoco, got '%s'", world.c_str());
    return 2;
  }
  if (config.lockstep) {
    ROS_FATAL(
        "clearbag_sim_node: lockstep needs world: mujoco (the kinematic stand-in runs on wall "
        "time)");
    return 2;
  }
  const clearbag::RobotDescription sawyer = clearbag::sawyer_description();
  const JointVector lower = sawyer.lower_limits(), upper = sawyer.upper_limits();
  SimRobot robot;
  robot.q = sawyer.q_neutral;
  // initial_q_rad: a list of 7 angles [rad] (from a parameter file), or the same as a
  // comma-separated string (command line: _initial_q_rad:=0.1,0.2,...).
  if (pnh.hasParam("initial_q_rad")) {
    std::vector<double> q0;
    std::string text;
    if (!pnh.getParam("initial_q_rad", q0) && pnh.getParam("initial_q_rad", text)) {
      std::replace(text.begin(), text.end(), ',', ' ');
      text.erase(
          std::remove_if(text.begin(), text.end(), [](char c) { return c == '[' || c == ']'; }),
          text.end());
      std::istringstream in(text);
      for (double v; in >> v;) q0.push_back(v);
    }
    if (q0.size() != 7 || !Eigen::Map<const JointVector>(q0.data()).allFinite()) {
      ROS_FATAL("clearbag_sim_node: initial_q_rad: expected 7 finite joint angles [rad]");
      return 2;
    }
    for (int j = 0; j < 7; ++j) robot.q[j] = std::clamp(q0[j], lower[j], upper[j]);
  }

  ros::Subscriber cmd_sub = nh.subscribe<intera_core_msgs::JointCommand>(
      config.robot.command_topic, 10, &SimRobot::on_command, &robot,
      ros::TransportHints().tcpNoDelay());
  ros::Subscriber grip_sub = nh.subscribe<clearbag_msgs::GripperCommand>(
      config.robot.gripper_command_topic, 10, &SimRobot::on_gripper, &robot);
  robot.command_timeout_s = config.command_timeout_s;
  ros::Subscriber enable_sub =
      nh.subscribe<std_msgs::Bool>("/robot/set_super_enable", 10, &SimRobot::on_enable, &robot);
  ros::Subscriber estop_sub =
      nh.subscribe<std_msgs::Bool>("/clearbag/sim/estop", 10, &SimRobot::on_estop, &robot);
  ros::Subscriber timeout_sub = nh.subscribe<std_msgs::Float64>(
      "/robot/limb/right/joint_command_timeout", 1, &SimRobot::on_timeout, &robot);
  ros::Publisher state_pub =
      nh.advertise<intera_core_msgs::RobotAssemblyState>("/robot/state", 10, true);
  const bool intera_gripper = config.robot.gripper == "intera";
  pnh.param<bool>("gripper_calibrated", robot.gripper_calibrated, !intera_gripper);
  pnh.param<int>("gripper_lost_calibrations", robot.lost_calibrations, 0);
  ros::Subscriber io_sub;
  ros::Publisher io_pub;
  if (intera_gripper) {
    io_sub = nh.subscribe<intera_core_msgs::IOComponentCommand>(
        config.robot.intera_gripper.command_topic, 10, &SimRobot::on_io_command, &robot);
    io_pub =
        nh.advertise<intera_core_msgs::IODeviceStatus>(config.robot.intera_gripper.state_topic, 10);
  }
  ros::Publisher js_pub = nh.advertise<sensor_msgs::JointState>(config.robot.joint_state_topic, 10);
  ros::Publisher grip_pub =
      nh.advertise<clearbag_msgs::GripperState>(config.robot.gripper_state_topic, 10);
  ros::Publisher color_pub = nh.advertise<sensor_msgs::Image>(config.color_topic, 2);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>(config.depth_topic, 2);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>(config.info_topic, 2);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  cr::SyntheticCameraConfig cam_config;
  cam_config.width_px = config.width_px;
  cam_config.height_px = config.height_px;
  cam_config.rate_hz = config.camera_rate_hz;
  cam_config.seed = config.seed;
  const cr::SyntheticCamera camera(cam_config);
  const std::string optical_frame = "camera_color_optical_frame";
  // Pre-serialise-able messages: the images do not change, only their stamps.
  sensor_msgs::Image color_msg =
      cr::image_to_message(camera.frame_at(0).color_bgr, 0, optical_frame);
  sensor_msgs::Image depth_msg =
      cr::image_to_message(clearbag::depth_m_to_mm(camera.frame_at(0).depth_m), 0, optical_frame);
  sensor_msgs::CameraInfo info_msg =
      cr::camera_info_to_message(camera.intrinsics(), 0, optical_frame);
  std::thread camera_thread([&] {
    run_at(config.camera_rate_hz, [&] {
      const ros::Time stamp = ros::Time::now();
      color_msg.header.stamp = depth_msg.header.stamp = info_msg.header.stamp = stamp;
      color_pub.publish(color_msg);
      depth_pub.publish(depth_msg);
      info_pub.publish(info_msg);
    });
  });

  ROS_INFO(
      "clearbag_sim_node (kinematic stand-in): joint states at %.0f Hz, camera %dx%d at %.0f Hz",
      config.joint_state_rate_hz, config.width_px, config.height_px, config.camera_rate_hz);
  // The joint-state loop stands in for the robot's own real-time controller: give it SCHED_FIFO
  // when allowed, so a busy machine does not make it look like a robot that stopped reporting.
  {
    sched_param sp{};
    sp.sched_priority = 10;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0)
      ROS_WARN("clearbag_sim_node: joint-state loop runs at normal priority (SCHED_FIFO refused)");
  }
  const double dt = 1.0 / config.joint_state_rate_hz;
  std::uint64_t cycle = 0;
  state_pub.publish(robot.assembly_state());
  run_at(config.joint_state_rate_hz, [&] {
    clearbag::JointState s;
    double opening;
    {
      std::lock_guard<std::mutex> lock(robot.mutex);
      // As Sawyer: no command for the command timeout, or motors disabled: the arm holds.
      const bool fresh = cr::steady_now_s() - robot.command_received_s <= robot.command_timeout_s;
      const JointVector qdot = fresh && robot.enabled ? robot.qdot_cmd : JointVector::Zero();
      robot.q = (robot.q + dt * qdot).cwiseMax(lower).cwiseMin(upper);
      const double step = 0.1 * dt;
      robot.opening_m += std::clamp(robot.opening_target_m - robot.opening_m, -step, step);
      s.q_rad = robot.q;
      s.qdot_rad_s = qdot;
      opening = robot.opening_m;
    }
    s.stamp_s = ros::Time::now().toSec();
    sensor_msgs::JointState msg = cr::joint_state_to_message(s);
    msg.name.push_back("head_pan");  // as on the real robot: arm joints plus the head
    msg.position.push_back(0.0);
    msg.velocity.push_back(0.0);
    msg.effort.push_back(0.0);
    js_pub.publish(msg);
    if (++cycle % 5 == 0) {
      state_pub.publish(robot.assembly_state());  // /robot/state at 20 Hz
      if (intera_gripper) io_pub.publish(robot.io_status());
    }
    clearbag_msgs::GripperState g;
    g.header.stamp = msg.header.stamp;
    g.opening_m = opening;
    grip_pub.publish(g);
  });
  camera_thread.join();
  spinner.stop();
  std::fprintf(
      stderr,
      "clearbag_sim_node: %llu commands, %llu rejected; gripper: %llu calibrations, %llu position "
      "commands before calibration\n",
      static_cast<unsigned long long>(robot.commands),
      static_cast<unsigned long long>(robot.bad_commands),
      static_cast<unsigned long long>(robot.calibrations),
      static_cast<unsigned long long>(robot.positions_before_calibration));
  return 0;
}

#include "clearbag/ros/ros_config.hpp"

#include <ros/node_handle.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "clearbag/core/errors.hpp"

namespace clearbag::ros {
namespace {

template <class T>
void require(bool ok, const std::string& field, const T& value, const char* expected) {
  if (ok) return;
  std::ostringstream os;
  os << field << " = " << value << ": expected " << expected;
  throw ConfigError(os.str());
}
bool positive(double x) { return std::isfinite(x) && x > 0; }
void require_topic(const std::string& field, const std::string& topic) {
  require(!topic.empty(), field, "''", "a topic name");
}

// Reads parameter `name` (relative to nh) into `value` when it is set.
template <class T>
void read(const ::ros::NodeHandle& nh, const std::string& name, T& value) {
  if (!nh.hasParam(name)) return;
  if (!nh.getParam(name, value))
    throw ConfigError("parameter " + nh.resolveName(name) + " has the wrong type");
}
void read(const ::ros::NodeHandle& nh, const std::string& name, Eigen::Vector3d& value) {
  if (!nh.hasParam(name)) return;
  std::vector<double> v;
  if (!nh.getParam(name, v) || v.size() != 3)
    throw ConfigError("parameter " + nh.resolveName(name) + ": expected a list of 3 numbers [m]");
  value = {v[0], v[1], v[2]};
}

void read_camera(const ::ros::NodeHandle& nh, RosCameraConfig& c) {
  read(nh, "color_topic", c.color_topic);
  read(nh, "depth_topic", c.depth_topic);
  read(nh, "info_topic", c.info_topic);
  read(nh, "use_depth", c.use_depth);
  read(nh, "max_skew_s", c.max_skew_s);
  read(nh, "max_frame_age_s", c.max_frame_age_s);
  read(nh, "queue_size", c.queue_size);
}
void read_guard(const ::ros::NodeHandle& nh, CommandGuardConfig& g) {
  read(nh, "joint_state_timeout_s", g.joint_state_timeout_s);
  read(nh, "command_timeout_s", g.command_timeout_s);
  read(nh, "velocity_scale", g.velocity_scale);
  read(nh, "position_margin_rad", g.position_margin_rad);
  read(nh, "limit_violation_tol_rad", g.limit_violation_tol_rad);
  read(nh, "stop_hold_s", g.stop_hold_s);
}
void read_robot(const ::ros::NodeHandle& nh, RosRobotConfig& r) {
  read(nh, "joint_state_topic", r.joint_state_topic);
  read(nh, "command_topic", r.command_topic);
  read(nh, "gripper_command_topic", r.gripper_command_topic);
  read(nh, "gripper_state_topic", r.gripper_state_topic);
  read(nh, "gripper", r.gripper);
  {
    const ::ros::NodeHandle g(nh, "intera_gripper");
    read(g, "command_topic", r.intera_gripper.command_topic);
    read(g, "state_topic", r.intera_gripper.state_topic);
    read(g, "min_position_m", r.intera_gripper.min_position_m);
    read(g, "max_position_m", r.intera_gripper.max_position_m);
  }
  read(nh, "rate_hz", r.rate_hz);
  read(nh, "realtime_priority", r.realtime_priority);
  read_guard(::ros::NodeHandle(nh, "guard"), r.guard);
}

}  // namespace

void RosCameraConfig::validate() const {
  require_topic("camera.color_topic", color_topic);
  if (use_depth) require_topic("camera.depth_topic", depth_topic);
  require(positive(max_skew_s), "camera.max_skew_s", max_skew_s, "> 0 s");
  require(positive(max_frame_age_s), "camera.max_frame_age_s", max_frame_age_s, "> 0 s");
  require(queue_size >= 1, "camera.queue_size", queue_size, ">= 1");
}

void CameraModelConfig::validate() const {
  require(model == "paper" || model == "pinhole" || model == "none", "camera_model.model", model,
          "paper, pinhole or none");
  require(camera_eye_W.allFinite() && camera_target_W.allFinite() &&
              (camera_eye_W - camera_target_W).norm() > 1e-6,
          "camera_model.camera_eye_W", camera_eye_W.transpose(),
          "finite and apart from camera_target_W");
  require(std::isfinite(grasp_z_m), "camera_model.grasp_z_m", grasp_z_m, "finite [m]");
}

std::shared_ptr<const CameraModel> CameraModelConfig::make(const PinholeIntrinsics* K, int width_px,
                                                           int height_px) const {
  if (model == "none") return nullptr;
  if (model == "paper") {
    auto m = ScaleShiftCameraModel::paper_full_frame();
    if (width_px != m.width_px() || height_px != m.height_px()) {
      std::ostringstream os;
      os << "camera_model.model = paper is for " << m.width_px() << "x" << m.height_px()
         << " frames, the camera gives " << width_px << "x" << height_px
         << " (use pinhole, or none)";
      throw ConfigError(os.str());
    }
    return std::make_shared<ScaleShiftCameraModel>(m);
  }
  if (!K) return nullptr;
  return std::make_shared<PinholeCameraModel>(*K, look_at(camera_eye_W, camera_target_W), grasp_z_m);
}

void VisionNodeConfig::validate() const {
  require(!planner.empty(), "planner", "''", "a planner name");
  require(positive(rate_hz), "rate_hz", rate_hz, "> 0 Hz");
  require(!base_frame.empty(), "base_frame", "''", "a frame id");
  require_topic("proposals_topic", proposals_topic);
  if (publish_overlay) require_topic("overlay_topic", overlay_topic);
  require(max_proposals >= 1, "max_proposals", max_proposals, ">= 1");
  camera.validate();
  camera_model.validate();
}

void RosRobotConfig::validate() const {
  require_topic("robot.joint_state_topic", joint_state_topic);
  require_topic("robot.command_topic", command_topic);
  require_topic("robot.gripper_command_topic", gripper_command_topic);
  require_topic("robot.gripper_state_topic", gripper_state_topic);
  if (gripper != "clearbag" && gripper != "intera")
    throw ConfigError("robot.gripper: expected clearbag or intera, got '" + gripper + "'");
  intera_gripper.validate();
  require(std::isfinite(rate_hz) && rate_hz >= 100.0 && rate_hz <= 1000.0, "robot.rate_hz", rate_hz,
          "in [100, 1000] Hz (Sawyer stops the arm after a 0.2 s gap; its topics run at 100-800 Hz)");
  require(realtime_priority >= 0 && realtime_priority <= 99, "robot.realtime_priority", realtime_priority,
          "in [0, 99] (0 = normal scheduling)");
  guard.validate();
}

void ControlNodeConfig::validate() const {
  require_topic("proposals_topic", proposals_topic);
  require_topic("start_topic", start_topic);
  require_topic("stop_topic", stop_topic);
  require_topic("status_topic", status_topic);
  require(positive(max_proposal_age_s), "max_proposal_age_s", max_proposal_age_s, "> 0 s");
  require(behaviour == "grasp" || behaviour == "home", "behaviour", behaviour, "grasp or home");
  require(positive(home_gain_1_s), "home_gain_1_s", home_gain_1_s, "> 0 1/s");
  require(std::isfinite(tool_length_m) && tool_length_m >= 0 && tool_length_m < 0.5, "tool_length_m",
          tool_length_m, "in [0, 0.5) m");
  robot.validate();
  denoiser.validate();
  executor.validate();
}

void SimNodeConfig::validate() const {
  require(positive(joint_state_rate_hz), "joint_state_rate_hz", joint_state_rate_hz, "> 0 Hz");
  require(positive(camera_rate_hz), "camera_rate_hz", camera_rate_hz, "> 0 Hz");
  require(width_px >= 16 && height_px >= 16, "width_px", width_px, ">= 16 (and height_px >= 16)");
  require(positive(command_timeout_s), "command_timeout_s", command_timeout_s, "> 0 s");
  require_topic("color_topic", color_topic);
  require_topic("depth_topic", depth_topic);
  require_topic("info_topic", info_topic);
}

VisionNodeConfig load_vision_node_config(const ::ros::NodeHandle& nh) {
  VisionNodeConfig c;
  read(nh, "planner", c.planner);
  read(nh, "planner_config", c.planner_config);
  read(nh, "rate_hz", c.rate_hz);
  read(nh, "base_frame", c.base_frame);
  read(nh, "proposals_topic", c.proposals_topic);
  read(nh, "overlay_topic", c.overlay_topic);
  read(nh, "publish_overlay", c.publish_overlay);
  read(nh, "max_proposals", c.max_proposals);
  read_camera(::ros::NodeHandle(nh, "camera"), c.camera);
  ::ros::NodeHandle cm(nh, "camera_model");
  read(cm, "model", c.camera_model.model);
  read(cm, "camera_eye_W", c.camera_model.camera_eye_W);
  read(cm, "camera_target_W", c.camera_model.camera_target_W);
  read(cm, "grasp_z_m", c.camera_model.grasp_z_m);
  c.validate();
  return c;
}

ControlNodeConfig load_control_node_config(const ::ros::NodeHandle& nh) {
  ControlNodeConfig c;
  read(nh, "proposals_topic", c.proposals_topic);
  read(nh, "start_topic", c.start_topic);
  read(nh, "stop_topic", c.stop_topic);
  read(nh, "status_topic", c.status_topic);
  read(nh, "max_proposal_age_s", c.max_proposal_age_s);
  read(nh, "behaviour", c.behaviour);
  read(nh, "home_gain_1_s", c.home_gain_1_s);
  read(nh, "exit_when_stopped", c.exit_when_stopped);
  read(nh, "tool_length_m", c.tool_length_m);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  const ::ros::NodeHandle dn(nh, "denoiser");
  read(dn, "window_s", c.denoiser.window_s);
  read(dn, "max_count", c.denoiser.max_count);
  read(dn, "neighbour_radius_m", c.denoiser.neighbour_radius_m);
  read(dn, "theta_bin_rad", c.denoiser.theta_bin_rad);
  read(dn, "early_decision", c.denoiser.early_decision);
  read(dn, "early_share", c.denoiser.early_share);
  read(dn, "early_min_count", c.denoiser.early_min_count);
  const ::ros::NodeHandle ex(nh, "executor");
  read(ex, "pregrasp_height_m", c.executor.pregrasp_height_m);
  read(ex, "move_duration_s", c.executor.move_duration_s);
  read(ex, "descend_duration_s", c.executor.descend_duration_s);
  read(ex, "lift_duration_s", c.executor.lift_duration_s);
  read(ex, "hold_s", c.executor.hold_s);
  read(ex, "lift_position_m", c.executor.lift_position_m);
  read(ex, "close_force_n", c.executor.close_force_n);
  read(ex, "max_linear_speed_m_s", c.executor.max_linear_speed_m_s);
  read(ex, "max_angular_speed_rad_s", c.executor.max_angular_speed_rad_s);
  c.validate();
  return c;
}

SimNodeConfig load_sim_node_config(const ::ros::NodeHandle& nh) {
  SimNodeConfig c;
  read(nh, "joint_state_rate_hz", c.joint_state_rate_hz);
  read(nh, "camera_rate_hz", c.camera_rate_hz);
  read(nh, "width_px", c.width_px);
  read(nh, "height_px", c.height_px);
  read(nh, "command_timeout_s", c.command_timeout_s);
  read(nh, "seed", c.seed);
  read(nh, "color_topic", c.color_topic);
  read(nh, "depth_topic", c.depth_topic);
  read(nh, "info_topic", c.info_topic);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  c.validate();
  return c;
}

}  // namespace clearbag::ros

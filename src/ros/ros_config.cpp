#include "clearbag/ros/ros_config.hpp"

#include <ros/node_handle.h>

#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "clearbag/control/control_config_json.hpp"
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
  std::string text;  // also "x, y, z" or "[x, y, z]": a command line _name:=[...] arrives as text,
  if (!nh.getParam(name, v) && nh.getParam(name, text)) {  // and text keeps all 17 digits
    for (char& ch : text)
      if (ch == '[' || ch == ']' || ch == ',') ch = ' ';
    std::istringstream in(text);
    for (double x; in >> x;) v.push_back(x);
    if (!in.eof()) v.clear();
  }
  if (v.size() != 3 || !Eigen::Vector3d(v[0], v[1], v[2]).allFinite())
    throw ConfigError("parameter " + nh.resolveName(name) + ": expected a list of 3 numbers [m]");
  value = {v[0], v[1], v[2]};
}

// The parameter names of a CLEARBAG_READ_PARAMS list: each expression's last member name
// ("c.denoiser.window_s" -> "window_s"), which is the convention of config/ros.yaml.
std::vector<std::string> param_names(const std::string& list) {
  std::vector<std::string> names;
  std::string name;
  for (char ch : list + ",") {
    if (ch == ',') {
      names.push_back(name);
      name.clear();
    } else if (ch == '.') {
      name.clear();
    } else if (!std::isspace(static_cast<unsigned char>(ch))) {
      name += ch;
    }
  }
  return names;
}
template <class... T>
void read_params(const ::ros::NodeHandle& nh, const char* list, T&... values) {
  const std::vector<std::string> names = param_names(list);
  std::size_t i = 0;
  (read(nh, names.at(i++), values), ...);
}
// Reads each listed field from the parameter of the field's own name in nh's namespace.
#define CLEARBAG_READ_PARAMS(nh, ...) read_params(nh, #__VA_ARGS__, __VA_ARGS__)

void read_camera(const ::ros::NodeHandle& nh, RosCameraConfig& c) {
  CLEARBAG_READ_PARAMS(nh, c.color_topic, c.depth_topic, c.info_topic, c.use_depth, c.max_skew_s,
                       c.max_frame_age_s, c.queue_size, c.sync);
}
void read_robot(const ::ros::NodeHandle& nh, RosRobotConfig& r) {
  CLEARBAG_READ_PARAMS(nh, r.joint_state_topic, r.command_topic, r.gripper_command_topic, r.gripper_state_topic,
                       r.gripper, r.rate_hz, r.realtime_priority, r.lockstep, r.lockstep_cycle_topic,
                       r.joint_command_timeout_s, r.command_timeout_topic, r.dry_run, r.dry_run_prefix);
  auto& g = r.intera_gripper;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "intera_gripper"), g.command_topic, g.state_topic, g.min_position_m,
                       g.max_position_m, g.device, g.grip_signal, g.grip_below_m, g.calibrate_on_start,
                       g.max_holding_force_n);
  auto& gu = r.guard;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "guard"), gu.joint_state_timeout_s, gu.command_timeout_s,
                       gu.velocity_scale, gu.position_margin_rad, gu.limit_violation_tol_rad, gu.stop_hold_s);
}

}  // namespace

void RosCameraConfig::validate() const {
  require_topic("camera.color_topic", color_topic);
  if (use_depth) require_topic("camera.depth_topic", depth_topic);
  require(positive(max_skew_s), "camera.max_skew_s", max_skew_s, "> 0 s");
  require(positive(max_frame_age_s), "camera.max_frame_age_s", max_frame_age_s, "> 0 s");
  require(queue_size >= 1, "camera.queue_size", queue_size, ">= 1");
  require(sync == "approximate" || sync == "exact", "camera.sync", sync, "approximate or exact");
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
    const auto full = ScaleShiftCameraModel::paper_full_frame();
    // The paper's scale and centre, on the grasp plane (the cell's: -0.015 m for the clearbag
    // preset, the paper's c; lower by the tool length for the paper preset, whose c is a flange height).
    const Eigen::Vector3d c(full.p_W_centre().x(), full.p_W_centre().y(), grasp_z_m);
    const ScaleShiftCameraModel m(full.px_per_m(), full.centre_px(), c, full.width_px(), full.height_px());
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
  if (lockstep) require_topic("robot.lockstep_cycle_topic", lockstep_cycle_topic);
  require(std::isfinite(joint_command_timeout_s) && joint_command_timeout_s > 0 && joint_command_timeout_s <= 1.0,
          "robot.joint_command_timeout_s", joint_command_timeout_s, "in (0, 1] s");
  require_topic("robot.command_timeout_topic", command_timeout_topic);
  if (dry_run) require_topic("robot.dry_run_prefix", dry_run_prefix);
  require(realtime_priority >= 0 && realtime_priority <= 99, "robot.realtime_priority", realtime_priority,
          "in [0, 99] (0 = normal scheduling)");
  guard.validate();
}

void ControlNodeConfig::validate() const {
  require_topic("proposals_topic", proposals_topic);
  require_topic("start_topic", start_topic);
  require_topic("stop_topic", stop_topic);
  require_topic("status_topic", status_topic);
  if (robot.lockstep) require_topic("proposals_ack_topic", proposals_ack_topic);
  require(positive(max_proposal_age_s), "max_proposal_age_s", max_proposal_age_s, "> 0 s");
  require(behaviour == "grasp" || behaviour == "home", "behaviour", behaviour, "grasp or home");
  require(positive(home_gain_1_s), "home_gain_1_s", home_gain_1_s, "> 0 1/s");
  require(collect_hold == "home" || collect_hold == "still", "collect_hold", collect_hold, "home or still");
  require(std::isfinite(home_speed_ratio) && home_speed_ratio > 0 && home_speed_ratio <= 1, "home_speed_ratio",
          home_speed_ratio, "in (0, 1]");
  require_topic("robot_state_topic", robot_state_topic);
  cell.validate();
  robot.validate();
  denoiser.validate();
  executor.validate();
}

void SimNodeConfig::validate() const {
  require(positive(joint_state_rate_hz), "joint_state_rate_hz", joint_state_rate_hz, "> 0 Hz");
  require(positive(camera_rate_hz), "camera_rate_hz", camera_rate_hz, "> 0 Hz");
  require(width_px >= 16 && height_px >= 16, "width_px", width_px, ">= 16 (and height_px >= 16)");
  require(positive(command_timeout_s), "command_timeout_s", command_timeout_s, "> 0 s");
  require(std::isfinite(render_period_s) && render_period_s >= 0, "render_period_s", render_period_s, ">= 0 s");
  require(positive(lockstep_timeout_s), "lockstep_timeout_s", lockstep_timeout_s, "> 0 s");
  if (lockstep) require_topic("proposals_ack_topic", proposals_ack_topic);
  require_topic("color_topic", color_topic);
  require_topic("depth_topic", depth_topic);
  require_topic("info_topic", info_topic);
}

VisionNodeConfig load_vision_node_config(const ::ros::NodeHandle& nh) {
  VisionNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.planner, c.planner_config, c.planner_model, c.rate_hz, c.base_frame, c.proposals_topic, c.overlay_topic, c.markers_topic,
                       c.publish_overlay, c.max_proposals, c.lockstep, c.lockstep_frame_time_topic);
  read_camera(::ros::NodeHandle(nh, "camera"), c.camera);
  auto& m = c.camera_model;
  m.grasp_z_m = load_robot_cell(nh).grasp_z_m;  // the cell's grasp plane, unless set below
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "camera_model"), m.model, m.camera_eye_W, m.camera_target_W,
                       m.grasp_z_m);
  if (c.lockstep) c.camera.sync = "exact";
  c.camera.wait_for_info = c.lockstep && !c.camera.info_topic.empty();
  c.validate();
  return c;
}

ControlNodeConfig load_control_node_config(const ::ros::NodeHandle& nh) {
  ControlNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.proposals_topic, c.start_topic, c.stop_topic, c.status_topic, c.proposals_ack_topic,
                       c.max_proposal_age_s, c.behaviour, c.home_gain_1_s, c.collect_hold, c.exit_when_stopped,
                       c.home_speed_ratio, c.robot_state_topic, c.collision_topic, c.require_robot_state,
                       c.markers_topic);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  c.cell = load_robot_cell(nh);
  control::apply_cell(c.cell, c.executor);  // the executor's own parameters below override it
  auto& d = c.denoiser;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "denoiser"), d.window_s, d.max_count, d.neighbour_radius_m,
                       d.theta_bin_rad, d.early_decision, d.early_share, d.early_min_count);
  auto& e = c.executor;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "executor"), e.pregrasp_height_m, e.move_duration_s,
                       e.descend_duration_s, e.lift_duration_s, e.hold_s, e.lift_position_m, e.close_force_n,
                       e.max_linear_speed_m_s, e.max_angular_speed_rad_s, e.turn_before_carrying,
                       e.abort_if_nothing_held, e.open_opening_m, e.held_min_opening_m, e.held_min_force_fraction);
  c.validate();
  return c;
}

namespace {
// One namespace of cell parameters over `cell`: a file replaces everything (its preset and tool
// length included), else a preset (with this namespace's tool_length_m) does; then single fields.
void read_cell(const ::ros::NodeHandle& nh, control::RobotCell& cell) {
  std::string preset, file;
  read(nh, "preset", preset);
  read(nh, "file", file);
  double tool_length_m = cell.tool_length_m;
  read(nh, "tool_length_m", tool_length_m);
  if (!file.empty()) cell = control::read_robot_cell(file);
  else if (!preset.empty()) cell = control::robot_cell_preset(preset, tool_length_m);
  else cell.tool_length_m = tool_length_m;
  CLEARBAG_READ_PARAMS(nh, cell.table_z_m, cell.grasp_z_m, cell.floor_z_m, cell.lift_p_WE);
  read(nh, "workspace_min_W", cell.workspace.min_W);
  read(nh, "workspace_max_W", cell.workspace.max_W);
}
}  // namespace

control::RobotCell load_robot_cell(const ::ros::NodeHandle& nh) {
  control::RobotCell cell;
  read_cell(::ros::NodeHandle("/clearbag_cell"), cell);
  read_cell(::ros::NodeHandle(nh, "cell"), cell);
  try {
    cell.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("cell parameters: ") + e.what());
  }
  return cell;
}

void scale_executor_speeds(control::ExecutorConfig& e, double velocity_scale) {
  require(std::isfinite(velocity_scale) && velocity_scale > 0 && velocity_scale <= 1, "velocity_scale",
          velocity_scale, "in (0, 1]");
  e.controller.velocity_limit_rad_s *= velocity_scale;
  e.max_linear_speed_m_s *= velocity_scale;
  e.max_angular_speed_rad_s *= velocity_scale;
}

SimNodeConfig load_sim_node_config(const ::ros::NodeHandle& nh) {
  SimNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.joint_state_rate_hz, c.camera_rate_hz, c.width_px, c.height_px, c.command_timeout_s,
                       c.seed, c.color_topic, c.depth_topic, c.info_topic, c.render_period_s, c.lockstep,
                       c.lockstep_timeout_s, c.proposals_ack_topic, c.lockstep_frame_time_topic);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  c.validate();
  return c;
}

}  // namespace clearbag::ros

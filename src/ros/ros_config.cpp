#include "clearbag/ros/ros_config.hpp"

#include <ros/node_handle.h>

#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "clearbag/calib/camera_pose_file.hpp"
#include "clearbag/control/control_config_json.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/planners/planner_registry.hpp"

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
template <int N>
void read(const ::ros::NodeHandle& nh, const std::string& name,
          Eigen::Matrix<double, N, 1>& value) {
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
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N && i < static_cast<int>(v.size()); ++i) out[i] = v[i];
  if (v.size() != N || !out.allFinite())
    throw ConfigError("parameter " + nh.resolveName(name) + ": expected a list of " +
                      std::to_string(N) + " numbers");
  value = out;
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
  CLEARBAG_READ_PARAMS(nh, r.joint_state_topic, r.command_topic, r.gripper_command_topic,
                       r.gripper_state_topic, r.gripper, r.rate_hz, r.realtime_priority, r.lockstep,
                       r.lockstep_cycle_topic, r.joint_command_timeout_s, r.command_timeout_topic,
                       r.dry_run, r.dry_run_prefix);
  auto& g = r.intera_gripper;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "intera_gripper"), g.command_topic, g.state_topic,
                       g.min_position_m, g.max_position_m, g.device, g.grip_signal, g.grip_below_m,
                       g.calibrate_on_start, g.max_holding_force_n);
  auto& gu = r.guard;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "guard"), gu.joint_state_timeout_s,
                       gu.command_timeout_s, gu.velocity_scale, gu.position_margin_rad,
                       gu.limit_violation_tol_rad, gu.stop_hold_s);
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
  require(positive(px_per_m), "camera_model.px_per_m", px_per_m, "> 0 px/m");
  require(centre_px.allFinite(), "camera_model.centre_px", centre_px.transpose(), "finite [px]");
  require(p_W_centre.allFinite(), "camera_model.p_W_centre", p_W_centre.transpose(), "finite [m]");
  require(reference_width_px > 0 && reference_height_px > 0, "camera_model.reference_width_px",
          reference_width_px, "> 0 (and reference_height_px > 0)");
  require(pose_source == "look_at" || pose_source == "X_WC" || pose_source == "file" ||
              pose_source == "tf",
          "camera_model.pose_source", pose_source, "look_at, X_WC, file or tf");
  require(camera_eye_W.allFinite() && camera_target_W.allFinite() &&
              (camera_eye_W - camera_target_W).norm() > 1e-6,
          "camera_model.camera_eye_W", camera_eye_W.transpose(),
          "finite and apart from camera_target_W");
  require(p_WC.allFinite(), "camera_model.p_WC", p_WC.transpose(), "finite [m]");
  require(rpy_WC.allFinite(), "camera_model.rpy_WC", rpy_WC.transpose(), "finite [rad]");
#ifndef CLEARBAG_HAVE_TF2
  require(!(model == "pinhole" && pose_source == "tf"), "camera_model.pose_source", pose_source,
          "look_at, X_WC or file (this build has no tf2_ros: install libtf2-ros-dev)");
#endif
  if (model == "pinhole" && pose_source == "file")
    require(!pose_file.empty(), "camera_model.pose_file", "''",
            "the camera pose JSON (pose_source file)");
  require(std::isfinite(grasp_z_m), "camera_model.grasp_z_m", grasp_z_m, "finite [m]");
}

ScaleShiftCameraModel CameraModelConfig::scale_shift(int width_px, int height_px) const {
  return ScaleShiftCameraModel(px_per_m, centre_px, p_W_centre, reference_width_px,
                               reference_height_px)
      .resized(width_px, height_px);
}

std::optional<Eigen::Isometry3d> CameraModelConfig::configured_X_WC() const {
  if (pose_source == "look_at") return look_at(camera_eye_W, camera_target_W);
  if (pose_source == "X_WC") {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = calib::rotation_from_rpy(rpy_WC);
    X.translation() = p_WC;
    return X;
  }
  if (pose_source == "file") {
    try {
      return calib::read_camera_pose_file(pose_file).X_WC;
    } catch (const InputError& e) {
      throw ConfigError(std::string("camera_model.pose_file: ") + e.what());
    }
  }
  return std::nullopt;
}

std::shared_ptr<const CameraModel> CameraModelConfig::make(
    const PinholeIntrinsics* K, int width_px, int height_px,
    const std::optional<Eigen::Isometry3d>& X_WC) const {
  if (model == "none") return nullptr;
  if (model == "paper")
    return std::make_shared<ScaleShiftCameraModel>(scale_shift(width_px, height_px));
  if (!K) return nullptr;
  const std::optional<Eigen::Isometry3d> pose = X_WC ? X_WC : configured_X_WC();
  if (!pose) return nullptr;
  return std::make_shared<PinholeCameraModel>(*K, *pose, grasp_z_m);
}

void VisionNodeConfig::validate() const {
  require(!planner.empty(), "planner", "''", "a planner name");
  {
    std::string known;
    bool listed = false;
    for (const auto& [name, description] : planners::planner_names()) {
      known += (known.empty() ? "" : ", ") + name;
      listed = listed || name == planner;
    }
    require(listed, "planner", "'" + planner + "'", ("a known planner (" + known + ")").c_str());
  }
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
  require(
      std::isfinite(rate_hz) && rate_hz >= 100.0 && rate_hz <= 1000.0, "robot.rate_hz", rate_hz,
      "in [100, 1000] Hz (Sawyer stops the arm after a 0.2 s gap; its topics run at 100-800 Hz)");
  if (lockstep) require_topic("robot.lockstep_cycle_topic", lockstep_cycle_topic);
  require(std::isfinite(joint_command_timeout_s) && joint_command_timeout_s > 0 &&
              joint_command_timeout_s <= 1.0,
          "robot.joint_command_timeout_s", joint_command_timeout_s, "in (0, 1] s");
  require_topic("robot.command_timeout_topic", command_timeout_topic);
  if (dry_run) require_topic("robot.dry_run_prefix", dry_run_prefix);
  require(realtime_priority >= 0 && realtime_priority <= 99, "robot.realtime_priority",
          realtime_priority, "in [0, 99] (0 = normal scheduling)");
  guard.validate();
}

void ControlNodeConfig::validate() const {
  require_topic("proposals_topic", proposals_topic);
  require_topic("start_topic", start_topic);
  require_topic("stop_topic", stop_topic);
  require_topic("status_topic", status_topic);
  if (robot.lockstep) require_topic("proposals_ack_topic", proposals_ack_topic);
  require(positive(max_proposal_age_s), "max_proposal_age_s", max_proposal_age_s, "> 0 s");
  require(behaviour == "grasp" || behaviour == "home" || behaviour == "calibration_views" ||
              behaviour == "hover",
          "behaviour", behaviour, "grasp, home, calibration_views or hover");
  require(positive(home_gain_1_s), "home_gain_1_s", home_gain_1_s, "> 0 1/s");
  require(positive(max_perceive_s), "max_perceive_s", max_perceive_s, "> 0 s");
  require(positive(max_execute_s), "max_execute_s", max_execute_s, "> 0 s");
  require(std::isfinite(home_speed_ratio) && home_speed_ratio > 0 && home_speed_ratio <= 1,
          "home_speed_ratio", home_speed_ratio, "in (0, 1]");
  require_topic("robot_state_topic", robot_state_topic);
  cell.validate();
  robot.validate();
  denoiser.validate();
  executor.validate();
  reachability.validate();
  if (behaviour == "calibration_views") calibration_views.validate();
  hover.validate();
}

pipeline::PipelineConfig ControlNodeConfig::pipeline_config() const {
  pipeline::PipelineConfig c;
  c.max_perceive_s = max_perceive_s;
  c.max_execute_s = max_execute_s;
  c.denoiser = denoiser;
  c.executor = executor;
  c.reachability = reachability;
  return c;
}

void SimNodeConfig::validate() const {
  require(positive(joint_state_rate_hz), "joint_state_rate_hz", joint_state_rate_hz, "> 0 Hz");
  require(positive(camera_rate_hz), "camera_rate_hz", camera_rate_hz, "> 0 Hz");
  require(width_px >= 16 && height_px >= 16, "width_px", width_px, ">= 16 (and height_px >= 16)");
  require(positive(command_timeout_s), "command_timeout_s", command_timeout_s, "> 0 s");
  require(std::isfinite(render_period_s) && render_period_s >= 0, "render_period_s",
          render_period_s, ">= 0 s");
  require(positive(lockstep_timeout_s), "lockstep_timeout_s", lockstep_timeout_s, "> 0 s");
  if (lockstep) require_topic("proposals_ack_topic", proposals_ack_topic);
  require_topic("color_topic", color_topic);
  require_topic("depth_topic", depth_topic);
  require_topic("info_topic", info_topic);
}

VisionNodeConfig load_vision_node_config(const ::ros::NodeHandle& nh) {
  VisionNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.planner, c.planner_config, c.planner_model, c.rate_hz, c.base_frame,
                       c.proposals_topic, c.overlay_topic, c.markers_topic, c.publish_overlay,
                       c.max_proposals, c.lockstep, c.lockstep_frame_time_topic);
  read_camera(::ros::NodeHandle(nh, "camera"), c.camera);
  auto& m = c.camera_model;
  // The cell's grasp plane, unless camera_model/grasp_z_m (or p_W_centre) is set below.
  m.grasp_z_m = load_robot_cell(nh).grasp_z_m;
  m.p_W_centre.z() = m.grasp_z_m;
  const ::ros::NodeHandle mnh(nh, "camera_model");
  CLEARBAG_READ_PARAMS(mnh, m.model, m.px_per_m, m.centre_px, m.p_W_centre, m.reference_width_px,
                       m.reference_height_px, m.pose_source, m.camera_eye_W, m.camera_target_W,
                       m.p_WC, m.rpy_WC, m.pose_file, m.grasp_z_m);
  m.base_frame = c.base_frame;
  if (!mnh.hasParam("p_W_centre")) m.p_W_centre.z() = m.grasp_z_m;
  if (c.lockstep) c.camera.sync = "exact";
  c.camera.wait_for_info = c.lockstep && !c.camera.info_topic.empty();
  c.validate();
  // A pose file is read now, so that a missing or malformed one stops the node at start.
  if (m.model == "pinhole" && m.pose_source == "file") (void)m.configured_X_WC();
  return c;
}

ControlNodeConfig load_control_node_config(const ::ros::NodeHandle& nh) {
  ControlNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.proposals_topic, c.start_topic, c.stop_topic, c.status_topic,
                       c.proposals_ack_topic, c.max_proposal_age_s, c.behaviour, c.home_gain_1_s,
                       c.max_perceive_s, c.max_execute_s, c.exit_when_stopped, c.home_speed_ratio,
                       c.robot_state_topic, c.collision_topic, c.require_robot_state,
                       c.markers_topic);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  c.cell = load_robot_cell(nh);
  control::apply_cell(c.cell, c.executor);  // the executor's own parameters below override it
  auto& d = c.denoiser;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "denoiser"), d.window_s, d.max_count,
                       d.neighbour_radius_m, d.theta_bin_rad, d.early_decision, d.early_share,
                       d.early_min_count);
  auto& e = c.executor;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "executor"), e.pregrasp_height_m, e.move_duration_s,
                       e.descend_duration_s, e.lift_duration_s, e.hold_s, e.lift_position_m,
                       e.close_force_n, e.max_linear_speed_m_s, e.max_angular_speed_rad_s,
                       e.turn_before_carrying, e.abort_if_nothing_held, e.open_opening_m,
                       e.held_min_opening_m, e.held_min_force_fraction);
  auto& r = c.reachability;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "reachability"), r.enabled, r.min_cluster_size,
                       r.object_width_m, r.min_move_duration_s);
  auto& v = c.calibration_views;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "calibration_views"), v.pose_file, v.output_dir,
                       v.speed_ratio, v.gain_1_s, v.tolerance_rad, v.settle_s, v.still_rad_s,
                       v.move_timeout_s, v.frame_timeout_s, v.color_topic, v.info_topic,
                       v.board_squares_x, v.board_squares_y, v.board_square_m, v.board_marker_m);
  auto& h = c.hover;
  CLEARBAG_READ_PARAMS(::ros::NodeHandle(nh, "hover"), h.p_W_table, h.height_m,
                       h.max_linear_speed_m_s, h.max_angular_speed_rad_s, h.settle_s);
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
  if (!file.empty())
    cell = control::read_robot_cell(file);
  else if (!preset.empty())
    cell = control::robot_cell_preset(preset, tool_length_m);
  else
    cell.tool_length_m = tool_length_m;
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
  require(std::isfinite(velocity_scale) && velocity_scale > 0 && velocity_scale <= 1,
          "velocity_scale", velocity_scale, "in (0, 1]");
  e.controller.velocity_limit_rad_s *= velocity_scale;
  e.max_linear_speed_m_s *= velocity_scale;
  e.max_angular_speed_rad_s *= velocity_scale;
}

SimNodeConfig load_sim_node_config(const ::ros::NodeHandle& nh) {
  SimNodeConfig c;
  CLEARBAG_READ_PARAMS(nh, c.joint_state_rate_hz, c.camera_rate_hz, c.width_px, c.height_px,
                       c.command_timeout_s, c.seed, c.color_topic, c.depth_topic, c.info_topic,
                       c.render_period_s, c.lockstep, c.lockstep_timeout_s, c.proposals_ack_topic,
                       c.lockstep_frame_time_topic);
  read_robot(::ros::NodeHandle(nh, "robot"), c.robot);
  c.validate();
  return c;
}

}  // namespace clearbag::ros

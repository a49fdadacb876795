#pragma once
/// ControlConfig <-> JSON, header-only, for the edges (CLI, ROS, trials) that already use
/// nlohmann-json: the clearbag_control library itself stays Eigen-only.
///
/// The JSON mirrors the struct: {"cell": {"preset": .., ..}, "executor": {.., "controller": {..}},
/// "denoiser": {..}, "kinematic_robot": {..}}. Missing fields keep their defaults; unknown fields
/// and wrong types throw ConfigError naming the field path (e.g. "executor.controller.kp"); the
/// result is validated (ConfigError names the field). Vectors are JSON arrays (kp/kd also accept
/// one number for all six rows). The readers follow core/json_config.hpp: one X-macro field list
/// per struct for reading and writing.

#include <nlohmann/json.hpp>
#include <string>

#include "clearbag/control/control_config.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/json_config.hpp"

namespace clearbag::control {

namespace json_detail {

// One list of fields per struct for both directions (core/json_config.hpp).
// clang-format off
#define CLEARBAG_CONTROLLER_FIELDS(X) \
  X(derivative_window) X(use_feedforward) X(angular_feedforward) X(period_s) \
  X(velocity_limit_rad_s) X(joint_limit_margin_rad) X(singular_value_threshold) X(max_damping) \
  X(floor_z_m)
#define CLEARBAG_EXECUTOR_FIELDS(X) \
  X(pregrasp_height_m) X(move_duration_s) X(descend_duration_s) X(lift_duration_s) X(hold_s) \
  X(lift_position_m) X(lift_theta_rad) X(turn_before_carrying) X(max_linear_speed_m_s) \
  X(max_angular_speed_rad_s) X(settle_timeout_s) X(position_tolerance_m) X(angle_tolerance_rad) \
  X(open_opening_m) X(open_timeout_s) X(close_force_n) X(close_timeout_s) X(gripper_settle_s) \
  X(held_min_opening_m) X(held_min_force_fraction) X(loss_debounce_s) X(abort_if_nothing_held)
#define CLEARBAG_DENOISER_FIELDS(X) \
  X(window_s) X(max_count) X(neighbour_radius_m) X(theta_bin_rad) X(early_decision) \
  X(early_share) X(early_min_count)
#define CLEARBAG_CELL_FIELDS(X) \
  X(tool_length_m) X(table_z_m) X(grasp_z_m) X(floor_z_m) X(lift_p_WE)
#define CLEARBAG_KINEMATIC_ROBOT_FIELDS(X) \
  X(period_s) X(delay_cycles) X(velocity_noise_rad_s) X(position_noise_rad) X(seed) \
  X(gripper_speed_m_s) X(gripper_max_opening_m) X(max_time_s) X(object_width_m)
// clang-format on

/// kp and kd: an array of 6 gains, or one number for all six rows.
inline void read_gains(const nlohmann::json& value, Vector6d& gains) {
  if (value.is_number())
    gains.setConstant(value.get<double>());
  else
    detail::read_value(value, gains);
}

inline void read(const nlohmann::json& j, const std::string& path, ControllerConfig& c) {
  detail::read_config_keys(j, path, [&c](const std::string& key, const nlohmann::json& value) {
    if (key == "kp" || key == "kd") {
      read_gains(value, key == "kp" ? c.kp : c.kd);
      return true;
    }
    CLEARBAG_CONTROLLER_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    return false;
  });
}

inline nlohmann::json write(const ControllerConfig& c) {
  nlohmann::json j = {{"kp", detail::write_value(c.kp)}, {"kd", detail::write_value(c.kd)}};
  CLEARBAG_CONTROLLER_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  return j;
}

inline void read(const nlohmann::json& j, const std::string& path, ExecutorConfig& c) {
  detail::read_config_keys(j, path,
                           [&c, &path](const std::string& key, const nlohmann::json& value) {
                             if (key == "controller") {
                               read(value, detail::field_path(path, key), c.controller);
                               return true;
                             }
                             CLEARBAG_EXECUTOR_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
                             return false;
                           });
}

inline nlohmann::json write(const ExecutorConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_EXECUTOR_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["controller"] = write(c.controller);
  return j;
}

CLEARBAG_CONFIG_FLAT_JSON(read, write, DenoiserConfig, CLEARBAG_DENOISER_FIELDS)

/// A cell: {"preset": "clearbag" | "paper", then any field to override}. The preset (default
/// "clearbag") is built with the tool_length_m given here, then the other fields override it.
inline RobotCell read_cell(const nlohmann::json& j, const std::string& path) {
  std::string preset = "clearbag";
  RobotCell defaults;
  // The preset and the tool length first: the preset is built with them. The second pass reads
  // every field over it and refuses unknown ones.
  detail::read_config_keys(j, path, [&](const std::string& key, const nlohmann::json& value) {
    if (key == "preset") detail::read_value(value, preset);
    if (key == "tool_length_m") detail::read_value(value, defaults.tool_length_m);
    return true;
  });
  RobotCell c = robot_cell_preset(preset, defaults.tool_length_m);
  detail::read_config_keys(j, path, [&c](const std::string& key, const nlohmann::json& value) {
    if (key == "preset") return true;
    CLEARBAG_CELL_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    if (key == "workspace_min_W" || key == "workspace_max_W") {
      detail::read_value(value, key == "workspace_min_W" ? c.workspace.min_W : c.workspace.max_W);
      return true;
    }
    return false;
  });
  return c;
}

inline nlohmann::json write(const RobotCell& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_CELL_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["workspace_min_W"] = detail::write_value(c.workspace.min_W);
  j["workspace_max_W"] = detail::write_value(c.workspace.max_W);
  return j;
}

CLEARBAG_CONFIG_FLAT_JSON(read, write, KinematicRobotConfig, CLEARBAG_KINEMATIC_ROBOT_FIELDS)

}  // namespace json_detail

/// Reads a ControlConfig from JSON (defaults for missing fields) and validates it.
/// Throws ConfigError (an InputError) naming the field: unknown, wrong type or out of range.
inline ControlConfig control_config_from_json(const nlohmann::json& j) {
  ControlConfig c;
  if (j.is_object() && j.contains("cell")) c.cell = json_detail::read_cell(j.at("cell"), "cell");
  apply_cell(c.cell, c.executor);  // explicit executor fields below override the cell's
  detail::read_config_keys(j, "", [&c](const std::string& key, const nlohmann::json& value) {
    if (key == "cell") return true;  // read first
    if (key == "executor") json_detail::read(value, key, c.executor);
    if (key == "denoiser") json_detail::read(value, key, c.denoiser);
    if (key == "kinematic_robot") json_detail::read(value, key, c.kinematic_robot);
    return key == "executor" || key == "denoiser" || key == "kinematic_robot";
  });
  c.validate();
  return c;
}

/// Every field of c, in the layout control_config_from_json reads.
inline nlohmann::json to_json(const ControlConfig& c) {
  return {{"cell", json_detail::write(c.cell)},
          {"executor", json_detail::write(c.executor)},
          {"denoiser", json_detail::write(c.denoiser)},
          {"kinematic_robot", json_detail::write(c.kinematic_robot)}};
}

/// A robot cell from JSON (json_detail::read_cell's layout), validated.
inline RobotCell robot_cell_from_json(const nlohmann::json& j) {
  RobotCell c = json_detail::read_cell(j, "cell");
  c.validate();
  return c;
}

/// The cell as JSON (every field; robot_cell_from_json reads it back).
inline nlohmann::json to_json(const RobotCell& c) { return json_detail::write(c); }

/// Reads a robot cell JSON file; errors name the path (and the field).
inline RobotCell read_robot_cell(const std::string& path) {
  return detail::load_json_config(path, "the robot cell file", robot_cell_from_json);
}

/// Reads a control config JSON file; errors name the path (and the field).
inline ControlConfig read_control_config(const std::string& path) {
  return detail::load_json_config(path, "the control config file", control_config_from_json);
}

}  // namespace clearbag::control

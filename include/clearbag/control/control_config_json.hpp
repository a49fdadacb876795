#pragma once
/// ControlConfig <-> JSON, header-only, for the edges (CLI, ROS, trials) that already use
/// nlohmann-json: the clearbag_control library itself stays Eigen-only.
///
/// The JSON mirrors the struct: {"cell": {"preset": .., ..}, "executor": {.., "controller": {..}},
/// "denoiser": {..}, "kinematic_robot": {..}}. Missing fields keep their defaults; unknown fields
/// and wrong types throw InputError naming the field path (e.g. "executor.controller.kp"); the
/// result is validated (ConfigError names the field). Vectors are JSON arrays (kp/kd also accept
/// one number for all six rows).

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "clearbag/control/control_config.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

namespace json_detail {

/// Reads the fields of one JSON object and complains about the ones nobody asked for.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object())
      throw InputError(where("") + ": expected a JSON object, got " + std::string(j_.type_name()));
  }
  /// Throws InputError for the first field that no reader asked for.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) throw InputError(where(it.key()) + ": unknown field");
  }
  const nlohmann::json* get(const std::string& key) {
    used_.insert(key);
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  std::string where(const std::string& key) const {
    return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
  }
  void number(const std::string& key, double& x) {
    if (const auto* v = get(key)) {
      if (!v->is_number()) throw InputError(where(key) + ": expected a number, got " + v->dump());
      x = v->get<double>();
    }
  }
  void integer(const std::string& key, int& x) {
    if (const auto* v = get(key)) {
      if (!v->is_number_integer())
        throw InputError(where(key) + ": expected an integer, got " + v->dump());
      x = v->get<int>();
    }
  }
  void unsigned64(const std::string& key, std::uint64_t& x) {
    if (const auto* v = get(key)) {
      if (!v->is_number_unsigned())
        throw InputError(where(key) + ": expected an integer >= 0, got " + v->dump());
      x = v->get<std::uint64_t>();
    }
  }
  void boolean(const std::string& key, bool& x) {
    if (const auto* v = get(key)) {
      if (!v->is_boolean())
        throw InputError(where(key) + ": expected true or false, got " + v->dump());
      x = v->get<bool>();
    }
  }
  template <int N>
  void vector(const std::string& key, Eigen::Matrix<double, N, 1>& x, bool scalar_ok = false) {
    if (const auto* v = get(key)) {
      if (scalar_ok && v->is_number()) {
        x.setConstant(v->get<double>());
        return;
      }
      if (!v->is_array() || static_cast<int>(v->size()) != N)
        throw InputError(where(key) + ": expected an array of " + std::to_string(N) +
                         " numbers, got " + v->dump());
      for (int i = 0; i < N; ++i) {
        if (!(*v)[i].is_number())
          throw InputError(where(key) + "[" + std::to_string(i) + "]: expected a number, got " +
                           (*v)[i].dump());
        x[i] = (*v)[i].get<double>();
      }
    }
  }
  void optional_number(const std::string& key, std::optional<double>& x) {
    if (const auto* v = get(key)) {
      if (v->is_null()) {
        x.reset();
      } else if (v->is_number()) {
        x = v->get<double>();
      } else {
        throw InputError(where(key) + ": expected a number or null, got " + v->dump());
      }
    }
  }

 private:
  const nlohmann::json& j_;
  std::string path_;
  std::set<std::string> used_;
};

template <int N>
nlohmann::json array(const Eigen::Matrix<double, N, 1>& x) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < N; ++i) a.push_back(x[i]);
  return a;
}

inline void read(ObjectReader& r, ControllerConfig& c) {
  r.vector<6>("kp", c.kp, true);
  r.vector<6>("kd", c.kd, true);
  r.integer("derivative_window", c.derivative_window);
  r.boolean("use_feedforward", c.use_feedforward);
  r.boolean("angular_feedforward", c.angular_feedforward);
  r.number("period_s", c.period_s);
  r.vector<kArmDof>("velocity_limit_rad_s", c.velocity_limit_rad_s);
  r.number("joint_limit_margin_rad", c.joint_limit_margin_rad);
  r.number("singular_value_threshold", c.singular_value_threshold);
  r.number("max_damping", c.max_damping);
  r.number("floor_z_m", c.floor_z_m);
}

inline nlohmann::json write(const ControllerConfig& c) {
  return {{"kp", array<6>(c.kp)},
          {"kd", array<6>(c.kd)},
          {"derivative_window", c.derivative_window},
          {"use_feedforward", c.use_feedforward},
          {"angular_feedforward", c.angular_feedforward},
          {"period_s", c.period_s},
          {"velocity_limit_rad_s", array<kArmDof>(c.velocity_limit_rad_s)},
          {"joint_limit_margin_rad", c.joint_limit_margin_rad},
          {"singular_value_threshold", c.singular_value_threshold},
          {"max_damping", c.max_damping},
          {"floor_z_m", c.floor_z_m}};
}

inline void read(ObjectReader& r, ExecutorConfig& c) {
  r.number("pregrasp_height_m", c.pregrasp_height_m);
  r.number("move_duration_s", c.move_duration_s);
  r.number("descend_duration_s", c.descend_duration_s);
  r.number("lift_duration_s", c.lift_duration_s);
  r.number("hold_s", c.hold_s);
  r.vector<3>("lift_position_m", c.lift_position_m);
  r.number("lift_theta_rad", c.lift_theta_rad);
  r.boolean("turn_before_carrying", c.turn_before_carrying);
  r.number("max_linear_speed_m_s", c.max_linear_speed_m_s);
  r.number("max_angular_speed_rad_s", c.max_angular_speed_rad_s);
  r.number("settle_timeout_s", c.settle_timeout_s);
  r.number("position_tolerance_m", c.position_tolerance_m);
  r.number("angle_tolerance_rad", c.angle_tolerance_rad);
  r.number("open_opening_m", c.open_opening_m);
  r.number("open_timeout_s", c.open_timeout_s);
  r.number("close_force_n", c.close_force_n);
  r.number("close_timeout_s", c.close_timeout_s);
  r.number("gripper_settle_s", c.gripper_settle_s);
  r.number("held_min_opening_m", c.held_min_opening_m);
  r.number("held_min_force_fraction", c.held_min_force_fraction);
  r.number("loss_debounce_s", c.loss_debounce_s);
  r.boolean("abort_if_nothing_held", c.abort_if_nothing_held);
  if (const auto* v = r.get("controller")) {
    ObjectReader sub(*v, r.where("controller"));
    read(sub, c.controller);
    sub.finish();
  }
}

inline nlohmann::json write(const ExecutorConfig& c) {
  return {{"pregrasp_height_m", c.pregrasp_height_m},
          {"move_duration_s", c.move_duration_s},
          {"descend_duration_s", c.descend_duration_s},
          {"lift_duration_s", c.lift_duration_s},
          {"hold_s", c.hold_s},
          {"lift_position_m", array<3>(c.lift_position_m)},
          {"lift_theta_rad", c.lift_theta_rad},
          {"turn_before_carrying", c.turn_before_carrying},
          {"max_linear_speed_m_s", c.max_linear_speed_m_s},
          {"max_angular_speed_rad_s", c.max_angular_speed_rad_s},
          {"settle_timeout_s", c.settle_timeout_s},
          {"position_tolerance_m", c.position_tolerance_m},
          {"angle_tolerance_rad", c.angle_tolerance_rad},
          {"open_opening_m", c.open_opening_m},
          {"open_timeout_s", c.open_timeout_s},
          {"close_force_n", c.close_force_n},
          {"close_timeout_s", c.close_timeout_s},
          {"gripper_settle_s", c.gripper_settle_s},
          {"held_min_opening_m", c.held_min_opening_m},
          {"held_min_force_fraction", c.held_min_force_fraction},
          {"loss_debounce_s", c.loss_debounce_s},
          {"abort_if_nothing_held", c.abort_if_nothing_held},
          {"controller", write(c.controller)}};
}

inline void read(ObjectReader& r, DenoiserConfig& c) {
  r.number("window_s", c.window_s);
  r.integer("max_count", c.max_count);
  r.number("neighbour_radius_m", c.neighbour_radius_m);
  r.number("theta_bin_rad", c.theta_bin_rad);
  r.boolean("early_decision", c.early_decision);
  r.number("early_share", c.early_share);
  r.integer("early_min_count", c.early_min_count);
}

inline nlohmann::json write(const DenoiserConfig& c) {
  return {{"window_s", c.window_s},
          {"max_count", c.max_count},
          {"neighbour_radius_m", c.neighbour_radius_m},
          {"theta_bin_rad", c.theta_bin_rad},
          {"early_decision", c.early_decision},
          {"early_share", c.early_share},
          {"early_min_count", c.early_min_count}};
}

/// A cell: {"preset": "clearbag" | "paper", then any field to override}. The preset (default
/// "clearbag") is built with the tool_length_m given here, then the other fields override it.
inline RobotCell read_cell(ObjectReader& r) {
  std::string preset = "clearbag";
  if (const auto* v = r.get("preset")) {
    if (!v->is_string())
      throw InputError(r.where("preset") + ": expected a string, got " + v->dump());
    preset = v->get<std::string>();
  }
  double tool_length_m = RobotCell{}.tool_length_m;
  r.number("tool_length_m", tool_length_m);
  RobotCell c = robot_cell_preset(preset, tool_length_m);
  r.number("table_z_m", c.table_z_m);
  r.number("grasp_z_m", c.grasp_z_m);
  r.number("floor_z_m", c.floor_z_m);
  r.vector<3>("lift_p_WE", c.lift_p_WE);
  r.vector<3>("workspace_min_W", c.workspace.min_W);
  r.vector<3>("workspace_max_W", c.workspace.max_W);
  return c;
}

inline nlohmann::json write(const RobotCell& c) {
  return {{"tool_length_m", c.tool_length_m},
          {"table_z_m", c.table_z_m},
          {"grasp_z_m", c.grasp_z_m},
          {"floor_z_m", c.floor_z_m},
          {"lift_p_WE", array<3>(c.lift_p_WE)},
          {"workspace_min_W", array<3>(c.workspace.min_W)},
          {"workspace_max_W", array<3>(c.workspace.max_W)}};
}

inline void read(ObjectReader& r, KinematicRobotConfig& c) {
  r.number("period_s", c.period_s);
  r.integer("delay_cycles", c.delay_cycles);
  r.number("velocity_noise_rad_s", c.velocity_noise_rad_s);
  r.number("position_noise_rad", c.position_noise_rad);
  r.unsigned64("seed", c.seed);
  r.number("gripper_speed_m_s", c.gripper_speed_m_s);
  r.number("gripper_max_opening_m", c.gripper_max_opening_m);
  r.optional_number("object_width_m", c.object_width_m);
  r.number("max_time_s", c.max_time_s);
}

inline nlohmann::json write(const KinematicRobotConfig& c) {
  nlohmann::json j = {{"period_s", c.period_s},
                      {"delay_cycles", c.delay_cycles},
                      {"velocity_noise_rad_s", c.velocity_noise_rad_s},
                      {"position_noise_rad", c.position_noise_rad},
                      {"seed", c.seed},
                      {"gripper_speed_m_s", c.gripper_speed_m_s},
                      {"gripper_max_opening_m", c.gripper_max_opening_m},
                      {"max_time_s", c.max_time_s}};
  j["object_width_m"] =
      c.object_width_m ? nlohmann::json(*c.object_width_m) : nlohmann::json(nullptr);
  return j;
}

}  // namespace json_detail

/// Reads a ControlConfig from JSON (defaults for missing fields) and validates it.
/// Throws InputError (unknown field, wrong type) or ConfigError (value out of range).
inline ControlConfig control_config_from_json(const nlohmann::json& j) {
  ControlConfig c;
  {
    json_detail::ObjectReader r(j, "");
    if (const auto* v = r.get("cell")) {
      json_detail::ObjectReader sub(*v, "cell");
      c.cell = json_detail::read_cell(sub);
      sub.finish();
    }
    apply_cell(c.cell, c.executor);  // explicit executor fields below override the cell's
    if (const auto* v = r.get("executor")) {
      json_detail::ObjectReader sub(*v, "executor");
      json_detail::read(sub, c.executor);
      sub.finish();
    }
    if (const auto* v = r.get("denoiser")) {
      json_detail::ObjectReader sub(*v, "denoiser");
      json_detail::read(sub, c.denoiser);
      sub.finish();
    }
    if (const auto* v = r.get("kinematic_robot")) {
      json_detail::ObjectReader sub(*v, "kinematic_robot");
      json_detail::read(sub, c.kinematic_robot);
      sub.finish();
    }
    r.finish();
  }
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
  json_detail::ObjectReader r(j, "cell");
  RobotCell c = json_detail::read_cell(r);
  r.finish();
  c.validate();
  return c;
}

/// The cell as JSON (every field; robot_cell_from_json reads it back).
inline nlohmann::json to_json(const RobotCell& c) { return json_detail::write(c); }

/// Reads a robot cell JSON file; errors name the path (and the field).
inline RobotCell read_robot_cell(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the robot cell file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  try {
    return robot_cell_from_json(j);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

/// Reads a JSON file; errors name the path (and the field).
inline ControlConfig read_control_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the control config file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  try {
    return control_config_from_json(j);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace clearbag::control

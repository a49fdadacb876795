#pragma once
/// SimConfig <-> JSON, header-only (core/json_config.hpp's pattern: one field list per struct).
///
/// The JSON mirrors the struct: {"timestep_s": .., "bag_params": {..}, "capture": {..},
/// "camera": {..}, "look": {..}}. It holds the world, not one run's: the bag state, the tip
/// material and the seed are per-run choices (flags, a trial's spec) and table_z_m is the robot
/// cell's, so neither is read nor written here. Missing fields keep their defaults; unknown fields
/// and wrong types throw ConfigError naming the field path ("sim.bag_params.nodes_x"); the result
/// is validated.

#include <nlohmann/json.hpp>
#include <string>

#include "clearbag/core/json_config.hpp"
#include "clearbag/sim/sim_config.hpp"

namespace clearbag::sim {

namespace json_detail {

// clang-format off
#define CLEARBAG_BAG_PARAMS_FIELDS(X) \
  X(size_x_m) X(size_y_m) X(nodes_x) X(nodes_y) X(particle_radius_m) X(ball_contact_radius_m) \
  X(mass_kg) X(zip_mass_fraction) X(top_slack) X(film_friction) X(film_damping_n_s_m) \
  X(tile_half_thickness_m) X(ball_radius_m) X(ball_mass_kg) X(max_center_offset_m) \
  X(mean_center_dx_m) X(zip_yaw_sd_rad) X(ball_offset_fraction) X(crumple_pushes) \
  X(crumple_ratio_min) X(crumple_ratio_max)
#define CLEARBAG_CAPTURE_PARAMS_FIELDS(X) \
  X(h_min_m) X(capture_gap_m) X(seal_bead_height_m) X(faces_push_seal) X(anchor_stiffness_n_m) \
  X(anchor_damping_n_s_m) X(grip_force_n) X(tape_fold_force_share) X(tape_seal_force_share) \
  X(drag_fold)
#define CLEARBAG_CAMERA_PARAMS_FIELDS(X) \
  X(width_px) X(height_px) X(px_per_m_at_target) X(p_W_target) X(distance_m) X(tilt_rad) \
  X(znear_m) X(zfar_m)
#define CLEARBAG_SIM_CONFIG_FIELDS(X) \
  X(timestep_s) X(solver_iterations) X(solver_tolerance) X(episode_timestep_s) X(max_speed_m_s) \
  X(max_speed_steps)
// clang-format on

CLEARBAG_CONFIG_FLAT_JSON(read, write, BagParams, CLEARBAG_BAG_PARAMS_FIELDS)
CLEARBAG_CONFIG_FLAT_JSON(read, write, CaptureParams, CLEARBAG_CAPTURE_PARAMS_FIELDS)
CLEARBAG_CONFIG_FLAT_JSON(read, write, CameraParams, CLEARBAG_CAMERA_PARAMS_FIELDS)
CLEARBAG_CONFIG_FLAT_JSON(read, write, FilmLook, CLEARBAG_FILM_LOOK_FIELDS)

}  // namespace json_detail

/// The world's settings from JSON (`path` names the object in messages) over `c`: the fields
/// given replace c's, the rest stay. Validates the result.
inline void read_sim_config(const nlohmann::json& j, const std::string& path, SimConfig& c) {
  detail::read_config_keys(j, path, [&](const std::string& key, const nlohmann::json& value) {
    const std::string at = detail::field_path(path, key);
    if (key == "bag_params") json_detail::read(value, at, c.bag_params);
    if (key == "capture") json_detail::read(value, at, c.capture);
    if (key == "camera") json_detail::read(value, at, c.camera);
    if (key == "look") json_detail::read(value, at, c.look);
    if (key == "bag_params" || key == "capture" || key == "camera" || key == "look") return true;
    CLEARBAG_SIM_CONFIG_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    return false;
  });
  c.validate();
}

/// Every field read_sim_config reads (not bag, tips, seed, table_z_m: see above).
inline nlohmann::json to_json(const SimConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_SIM_CONFIG_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["bag_params"] = json_detail::write(c.bag_params);
  j["capture"] = json_detail::write(c.capture);
  j["camera"] = json_detail::write(c.camera);
  j["look"] = json_detail::write(c.look);
  return j;
}

}  // namespace clearbag::sim

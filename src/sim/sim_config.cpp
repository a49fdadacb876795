#include "clearbag/sim/sim_config.hpp"

#include <cmath>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

TipMaterial parse_tip_material(const std::string& s) {
  if (s == "rubber") return TipMaterial::kRubber;
  if (s == "tape") return TipMaterial::kTape;
  throw ConfigError("tips: expected 'rubber' or 'tape', got '" + s + "'");
}
BagState parse_bag_state(const std::string& s) {
  if (s == "flat") return BagState::kFlat;
  if (s == "crumpled") return BagState::kCrumpled;
  throw ConfigError("bag: expected 'flat' or 'crumpled', got '" + s + "'");
}
std::string to_string(TipMaterial t) { return t == TipMaterial::kRubber ? "rubber" : "tape"; }
std::string to_string(BagState b) { return b == BagState::kFlat ? "flat" : "crumpled"; }

TipMaterialParams tip_material_params(TipMaterial t) {
  // Rubber: silicone/nitrile pads on polyethylene film, mu ~1.5-2 and compliant (soft contact,
  // longer time constant). Tape: PTFE/packing tape on film, mu ~0.3-0.4, hard.
  if (t == TipMaterial::kRubber) return {1.8, 0.004, 0.90};
  return {0.35, 0.004, 0.95};
}

namespace {
template <class T>
void check(bool ok, const char* field, T value, const char* expected) {
  if (ok) return;
  std::ostringstream os;
  os << "SimConfig." << field << ": expected " << expected << ", got " << value;
  throw ConfigError(os.str());
}
}  // namespace

void SimConfig::validate() const {
  check(timestep_s > 0 && timestep_s <= 0.005, "timestep_s", timestep_s, "in (0, 0.005] s");
  check(solver_iterations >= 5, "solver_iterations", solver_iterations, ">= 5");
  check(episode_timestep_s == 0 || (episode_timestep_s > 0 && episode_timestep_s <= 0.005),
        "episode_timestep_s", episode_timestep_s, "0 (= timestep_s) or in (0, 0.005] s");
  check(solver_tolerance > 0 && solver_tolerance <= 1e-3, "solver_tolerance", solver_tolerance,
        "in (0, 1e-3]");
  check(std::isfinite(table_z_m), "table_z_m", table_z_m, "finite");
  check(max_speed_m_s > 0, "max_speed_m_s", max_speed_m_s, "> 0");
  check(max_speed_steps >= 1, "max_speed_steps", max_speed_steps, ">= 1");
  const auto& b = bag_params;
  check(b.size_x_m > 0.05 && b.size_x_m < 0.5, "bag_params.size_x_m", b.size_x_m,
        "in (0.05, 0.5) m");
  check(b.size_y_m > 0.05 && b.size_y_m < 0.5, "bag_params.size_y_m", b.size_y_m,
        "in (0.05, 0.5) m");
  check(b.nodes_x >= 4 && b.nodes_x <= 40, "bag_params.nodes_x", b.nodes_x, "in [4, 40]");
  check(b.nodes_y >= 4 && b.nodes_y <= 40, "bag_params.nodes_y", b.nodes_y, "in [4, 40]");
  check(b.particle_radius_m > 0.0002 && b.particle_radius_m < 0.01, "bag_params.particle_radius_m",
        b.particle_radius_m, "in (0.0002, 0.01) m");
  check(b.tile_half_thickness_m > 0 && b.tile_half_thickness_m <= b.particle_radius_m,
        "bag_params.tile_half_thickness_m", b.tile_half_thickness_m, "in (0, particle_radius_m]");
  check(b.mass_kg > 0, "bag_params.mass_kg", b.mass_kg, "> 0");
  check(b.zip_mass_fraction >= 0 && b.zip_mass_fraction < 0.9, "bag_params.zip_mass_fraction",
        b.zip_mass_fraction, "in [0, 0.9)");
  check(b.top_slack >= 0 && b.top_slack < 0.5, "bag_params.top_slack", b.top_slack, "in [0, 0.5)");
  check(b.film_friction > 0, "bag_params.film_friction", b.film_friction, "> 0");
  check(std::isfinite(b.film_damping_n_s_m) && b.film_damping_n_s_m > 0 &&
            b.film_damping_n_s_m <= 0.01,
        "bag_params.film_damping_n_s_m", b.film_damping_n_s_m, "in (0, 0.01] N s/m");
  check(b.ball_radius_m > 0.005, "bag_params.ball_radius_m", b.ball_radius_m, "> 0.005 m");
  check(b.ball_contact_radius_m >= b.particle_radius_m && b.ball_contact_radius_m < 0.01,
        "bag_params.ball_contact_radius_m", b.ball_contact_radius_m,
        "in [particle_radius_m, 0.01) m");
  check(b.ball_mass_kg > 0, "bag_params.ball_mass_kg", b.ball_mass_kg, "> 0");
  check(std::isfinite(b.mean_center_dx_m) && std::abs(b.mean_center_dx_m) < 0.1,
        "bag_params.mean_center_dx_m", b.mean_center_dx_m, "|dx| < 0.1 m");
  check(b.zip_yaw_sd_rad >= 0 && b.zip_yaw_sd_rad <= M_PI, "bag_params.zip_yaw_sd_rad",
        b.zip_yaw_sd_rad, "in [0, pi] rad");
  check(b.crumple_pushes >= 1, "bag_params.crumple_pushes", b.crumple_pushes, ">= 1");
  check(b.crumple_ratio_min > 0 && b.crumple_ratio_min <= b.crumple_ratio_max &&
            b.crumple_ratio_max < 0.7,
        "bag_params.crumple_ratio_min/max", b.crumple_ratio_min, "0 < min <= max < 0.7");
  const auto& c = capture;
  check(c.h_min_m >= 0, "capture.h_min_m", c.h_min_m, ">= 0 m");
  check(c.capture_gap_m > 0 && c.capture_gap_m < 0.04, "capture.capture_gap_m", c.capture_gap_m,
        "in (0, 0.04) m");
  check(c.anchor_stiffness_n_m > 0, "capture.anchor_stiffness_n_m", c.anchor_stiffness_n_m, "> 0");
  check(c.anchor_damping_n_s_m >= 0, "capture.anchor_damping_n_s_m", c.anchor_damping_n_s_m,
        ">= 0");
  check(c.grip_force_n > 0, "capture.grip_force_n", c.grip_force_n, "> 0");
  check(c.tape_fold_force_share >= 0 && c.tape_fold_force_share <= 1,
        "capture.tape_fold_force_share", c.tape_fold_force_share, "in [0, 1]");
  check(c.tape_seal_force_share >= 0 && c.tape_seal_force_share <= 1,
        "capture.tape_seal_force_share", c.tape_seal_force_share, "in [0, 1]");
  const auto& k = camera;
  check(k.width_px > 0 && k.width_px <= 4096, "camera.width_px", k.width_px, "in (0, 4096]");
  check(k.height_px > 0 && k.height_px <= 4096, "camera.height_px", k.height_px, "in (0, 4096]");
  check(k.px_per_m_at_target > 0, "camera.px_per_m_at_target", k.px_per_m_at_target, "> 0");
  check(k.distance_m > 0.1, "camera.distance_m", k.distance_m, "> 0.1 m");
  check(std::abs(k.tilt_rad) < 1.2, "camera.tilt_rad", k.tilt_rad, "|tilt| < 1.2 rad");
  check(k.znear_m > 0 && k.zfar_m > k.znear_m, "camera.znear_m/zfar_m", k.znear_m,
        "0 < znear < zfar");
  try {
    look.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("SimConfig.look: ") + e.what());
  }
}

}  // namespace clearbag::sim

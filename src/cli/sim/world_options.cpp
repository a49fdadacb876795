// Options that change the simulated world (sim::SimConfig), shared by the `clearbag sim` commands
// that build one: the bag's size and particles, the capture model's h_min, the solver's numerics,
// and a film look tried for one run.
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "sim/sim_cli.hpp"

namespace clearbag::cli {

namespace {

/// "25x27" -> (25, 27); both positive.
std::pair<double, double> parse_pair(const std::string& s, const char* option) {
  double a = 0, b = 0;
  char x = 0;
  std::istringstream is(s);
  if (!(is >> a >> x >> b) || (x != 'x' && x != 'X') || !(a > 0) || !(b > 0) || !is.eof())
    throw InputError(std::string(option) + " must look like 25x27 (two positive numbers), got '" +
                     s + "'");
  return {a, b};
}

}  // namespace

void add_world_options(CLI::App* cmd, WorldOptions& o, unsigned groups) {
  if (groups & kBagGeometryOptions) {
    cmd->add_option(
        "--bag-size-cm", o.bag_size_cm,
        "XxY: another bag size in cm (default 25x27, the recorded bag's), the same film per area "
        "(mass scaled); docs/design/default_bag.md");
    cmd->add_option(
        "--bag-nodes", o.bag_nodes,
        "NXxNY: particles per layer (default 12x13; 10x11 at 18x20 cm: keep the pitch near 2 cm)");
    cmd->add_option(
        "--ball-contact-radius-mm", o.ball_contact_radius_mm,
        "BagParams::ball_contact_radius_m in mm: the film particles' radius as the ball meets them "
        "(default 4; 1.5 = the particle's own sphere)");
  }
  if (groups & kCaptureOptions) {
    cmd->add_option("--h-min-scale", o.h_min_scale,
                    "Scale the capture model's h_min (sensitivity runs: 0.75, 1.25)")
        ->check(CLI::Range(0.05, 10.0));
    cmd->add_option("--tape-fold-share", o.tape_fold_share,
                    "CaptureParams::tape_fold_force_share: the share of the squeeze that film "
                    "other than the seal "
                    "carries between tape pads (for calibration and sensitivity runs)")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--tape-seal-share", o.tape_seal_share,
                    "CaptureParams::tape_seal_force_share: the share of the squeeze that the "
                    "seal bead carries between tape pads (for calibration and sensitivity runs)")
        ->check(CLI::Range(0.0, 1.0));
  }
  if (groups & kNumericsOptions) {
    cmd->add_option(
        "--solver-tolerance", o.solver_tolerance,
        "SimConfig::solver_tolerance, the episode's CG tolerance (default 1e-8; for comparison)");
    cmd->add_option(
        "--solver-iterations", o.solver_iterations,
        "SimConfig::solver_iterations (default 40, also when settling; for comparison)");
    cmd->add_option(
        "--episode-timestep-ms", o.episode_timestep_ms,
        "SimConfig::episode_timestep_s in ms: the episode's physics step, states settled at 1 ms "
        "(default 1.25, 4 steps a 5 ms control cycle; 0 = the 1 ms settling step)");
    cmd->add_option("--film-damping", o.film_damping_n_s_m,
                    "BagParams::film_damping_n_s_m: viscous damping of each film particle's slide "
                    "joints against "
                    "the world, N s/m, the same in every phase (default 0.0005; "
                    "docs/design/film_damping.md)")
        ->check(CLI::Range(1e-6, 0.01));
    cmd->add_option("--max-speed", o.max_speed_m_s,
                    "SimConfig::max_speed_m_s: a body DoF faster than this (m/s; the ball's spin "
                    "20x, rad/s) for "
                    "--max-speed-steps steps in a row, or twice as fast once, makes the world "
                    "unstable (default 5; "
                    "for diagnosing unstable runs)")
        ->check(CLI::Range(0.1, 1000.0));
    cmd->add_option("--max-speed-steps", o.max_speed_steps,
                    "SimConfig::max_speed_steps: steps in a row over --max-speed that make a "
                    "runaway (default 3; "
                    "1 = any step: docs/design/runaway_rule.md)")
        ->check(CLI::Range(1, 1000));
  }
}

void apply_world_options(const WorldOptions& o, sim::SimConfig& cfg) {
  auto& bp = cfg.bag_params;
  if (!o.bag_size_cm.empty()) {
    const auto [x_cm, y_cm] = parse_pair(o.bag_size_cm, "--bag-size-cm");
    bp.mass_kg *=
        (0.01 * x_cm) * (0.01 * y_cm) / (bp.size_x_m * bp.size_y_m);  // same film per area
    bp.size_x_m = 0.01 * x_cm;
    bp.size_y_m = 0.01 * y_cm;
  }
  if (!o.bag_nodes.empty()) {
    const auto [nx, ny] = parse_pair(o.bag_nodes, "--bag-nodes");
    if (!(nx <= 1000 && ny <= 1000) || nx != static_cast<int>(nx) || ny != static_cast<int>(ny))
      throw InputError("--bag-nodes must be whole numbers up to 1000, got '" + o.bag_nodes + "'");
    bp.nodes_x = static_cast<int>(nx);
    bp.nodes_y = static_cast<int>(ny);
  }
  if (o.ball_contact_radius_mm > 0) bp.ball_contact_radius_m = 1e-3 * o.ball_contact_radius_mm;
  cfg.capture.h_min_m *= o.h_min_scale;
  if (o.tape_fold_share >= 0) cfg.capture.tape_fold_force_share = o.tape_fold_share;
  if (o.tape_seal_share >= 0) cfg.capture.tape_seal_force_share = o.tape_seal_share;
  if (o.solver_tolerance > 0) cfg.solver_tolerance = o.solver_tolerance;
  if (o.solver_iterations > 0) cfg.solver_iterations = o.solver_iterations;
  if (o.episode_timestep_ms >= 0) cfg.episode_timestep_s = 1e-3 * o.episode_timestep_ms;
  if (o.film_damping_n_s_m > 0) bp.film_damping_n_s_m = o.film_damping_n_s_m;
  if (o.max_speed_m_s > 0) cfg.max_speed_m_s = o.max_speed_m_s;
  if (o.max_speed_steps >= 1) cfg.max_speed_steps = o.max_speed_steps;
  cfg.validate();  // names the field a bad value landed in (e.g. nodes_x < 4)
}

void add_look_options(CLI::App* cmd, LookOptions& o) {
  cmd->add_option("--look", o.look,
                  "Change the film look for this run: name=value[,name=value] (the config's "
                  "sim.look fields; colours b/g/r, positions and directions x/y/z)");
  cmd->add_option("--look-file", o.look_file,
                  "Read the film look from this file (one 'name = value' per line) over the "
                  "config's sim.look; --look applies over it");
}

void apply_look_options(const LookOptions& o, sim::SimConfig& cfg) {
  const sim::FilmLook base =
      o.look_file.empty() ? cfg.look : sim::film_look_from_file(cfg.look, o.look_file);
  cfg.look = sim::with_look_overrides(base, o.look);
}

void record_world_options(const WorldOptions& o, const sim::SimConfig& cfg, nlohmann::json& r) {
  // The bag and the capture share always (a folder made without them is another world to
  // check_resume_config); the numerics only when set.
  const auto& bp = cfg.bag_params;
  r["bag_params"] = {
      {"size_x_m", bp.size_x_m}, {"size_y_m", bp.size_y_m},
      {"nodes_x", bp.nodes_x},   {"nodes_y", bp.nodes_y},
      {"mass_kg", bp.mass_kg},   {"ball_contact_radius_m", bp.ball_contact_radius_m}};
  r["tape_fold_force_share"] = cfg.capture.tape_fold_force_share;
  r["tape_seal_force_share"] = cfg.capture.tape_seal_force_share;
  if (o.solver_tolerance > 0) r["solver_tolerance"] = cfg.solver_tolerance;
  if (o.solver_iterations > 0) r["solver_iterations"] = cfg.solver_iterations;
  if (o.episode_timestep_ms >= 0) r["episode_timestep_s"] = cfg.episode_timestep_s;
  // Always: physics a folder's results depend on (check_resume_config compares them).
  r["film_damping_n_s_m"] = cfg.bag_params.film_damping_n_s_m;
  r["runaway_rule"] = {{"max_speed_m_s", cfg.max_speed_m_s},
                       {"max_speed_steps", cfg.max_speed_steps}};
}

}  // namespace clearbag::cli

// Options that change the simulated world (sim::SimConfig), shared by the `clearbag sim` commands
// that build one: the bag's size and particles, the capture model's h_min, the solver's numerics.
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
    throw InputError(std::string(option) + " must look like 25x27 (two positive numbers), got '" + s + "'");
  return {a, b};
}

}  // namespace

void add_world_options(CLI::App* cmd, WorldOptions& o, unsigned groups) {
  if (groups & kBagGeometryOptions) {
    cmd->add_option("--bag-size-cm", o.bag_size_cm,
                    "XxY: another bag size in cm (e.g. 25x27, the recorded bag's; default 18x20), the same film "
                    "per area (mass scaled); docs/sim.md \"Bag size\"");
    cmd->add_option("--bag-nodes", o.bag_nodes,
                    "NXxNY: particles per layer (default 10x11; e.g. 12x13 at 25x27 cm: keep the pitch near 2 cm)");
  }
  if (groups & kCaptureOptions)
    cmd->add_option("--h-min-scale", o.h_min_scale,
                    "Scale the capture model's h_min (sensitivity runs: 0.75, 1.25)")
        ->check(CLI::Range(0.05, 10.0));
  if (groups & kNumericsOptions) {
    cmd->add_option("--solver-tolerance", o.solver_tolerance,
                    "SimConfig::solver_tolerance, the episode's CG tolerance (default 1e-8; for comparison)");
    cmd->add_option("--solver-iterations", o.solver_iterations,
                    "SimConfig::solver_iterations (default 40, also when settling; for comparison)");
    cmd->add_option("--episode-timestep-ms", o.episode_timestep_ms,
                    "SimConfig::episode_timestep_s in ms: the episode's physics step, states settled at 1 ms "
                    "(default 0 = the 1 ms step; for comparison, docs/trials.md \"Speed\")");
    cmd->add_option("--episode-iterations", o.episode_iterations,
                    "SimConfig::episode_solver_iterations: the episode's CG cap, states settled at 40 "
                    "(default 0 = solver_iterations; for comparison)");
  }
}

void apply_world_options(const WorldOptions& o, sim::SimConfig& cfg) {
  auto& bp = cfg.bag_params;
  if (!o.bag_size_cm.empty()) {
    const auto [x_cm, y_cm] = parse_pair(o.bag_size_cm, "--bag-size-cm");
    bp.mass_kg *= (0.01 * x_cm) * (0.01 * y_cm) / (bp.size_x_m * bp.size_y_m);  // same film per area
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
  cfg.capture.h_min_m *= o.h_min_scale;
  if (o.solver_tolerance > 0) cfg.solver_tolerance = o.solver_tolerance;
  if (o.solver_iterations > 0) cfg.solver_iterations = o.solver_iterations;
  if (o.episode_timestep_ms >= 0) cfg.episode_timestep_s = 1e-3 * o.episode_timestep_ms;
  if (o.episode_iterations >= 0) cfg.episode_solver_iterations = o.episode_iterations;
  cfg.validate();  // names the field a bad value landed in (e.g. nodes_x < 4)
}

void record_world_options(const WorldOptions& o, const sim::SimConfig& cfg, nlohmann::json& r) {
  // Only what was set: records of default runs stay as they were.
  if (!o.bag_size_cm.empty() || !o.bag_nodes.empty())
    r["bag_params"] = {{"size_x_m", cfg.bag_params.size_x_m}, {"size_y_m", cfg.bag_params.size_y_m},
                       {"nodes_x", cfg.bag_params.nodes_x}, {"nodes_y", cfg.bag_params.nodes_y},
                       {"mass_kg", cfg.bag_params.mass_kg}};
  if (o.solver_tolerance > 0) r["solver_tolerance"] = cfg.solver_tolerance;
  if (o.solver_iterations > 0) r["solver_iterations"] = cfg.solver_iterations;
  if (o.episode_timestep_ms >= 0) r["episode_timestep_s"] = cfg.episode_timestep_s;
  if (o.episode_iterations >= 0) r["episode_solver_iterations"] = cfg.episode_solver_iterations;
}

}  // namespace clearbag::cli

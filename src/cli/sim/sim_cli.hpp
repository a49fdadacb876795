#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "clearbag/sim/sim_config.hpp"
#include "clearbag/trials/outcome.hpp"
#include "clearbag/trials/sweep.hpp"

namespace clearbag::cli {

/// Options that change the simulated world, one spelling for every `clearbag sim` command that
/// builds one (world_options.cpp). Unset values leave the SimConfig's defaults.
struct WorldOptions {
  std::string bag_size_cm;             ///< --bag-size-cm XxY [cm]; mass scaled by area
  std::string bag_nodes;               ///< --bag-nodes NXxNY particles per layer
  double ball_contact_radius_mm = -1;  ///< --ball-contact-radius-mm (> 0 to set) [mm]
  double h_min_scale = 1.0;            ///< --h-min-scale: CaptureParams::h_min_m x this
  double tape_fold_share =
      -1;  ///< --tape-fold-share: CaptureParams::tape_fold_force_share (>= 0 to set)
  double tape_seal_share =
      -1;  ///< --tape-seal-share: CaptureParams::tape_seal_force_share (>= 0 to set)
  double solver_tolerance = -1;     ///< --solver-tolerance (> 0 to set)
  int solver_iterations = -1;       ///< --solver-iterations (> 0 to set)
  double episode_timestep_ms = -1;  ///< --episode-timestep-ms (>= 0 to set) [ms]
  double film_damping_n_s_m = -1;   ///< --film-damping (> 0 to set) [N s/m]
  double max_speed_m_s = -1;        ///< --max-speed (> 0 to set) [m/s]
  int max_speed_steps = -1;         ///< --max-speed-steps (>= 1 to set)
};
/// Which option groups a command offers (a bit mask).
enum WorldOptionGroups : unsigned {
  kBagGeometryOptions = 1,  ///< --bag-size-cm, --bag-nodes, --ball-contact-radius-mm
  kCaptureOptions = 2,      ///< --h-min-scale, --tape-fold-share, --tape-seal-share
  kNumericsOptions = 4,     ///< --solver-tolerance, --solver-iterations, --episode-timestep-ms,
                            ///< --film-damping, --max-speed, --max-speed-steps
  kAllWorldOptions = 7,
};
void add_world_options(CLI::App* cmd, WorldOptions& o, unsigned groups);
/// Writes the set options into `cfg` and validates it; InputError naming the option for a value
/// that does not parse (e.g. --bag-size-cm 25), sim::SimConfig::validate's for one out of range.
void apply_world_options(const WorldOptions& o, sim::SimConfig& cfg);
/// The world into a run's JSON record: the bag (BagParams' size, particles, mass, ball contact) and
/// the tape fold share always, the solver numerics when set.
void record_world_options(const WorldOptions& o, const sim::SimConfig& cfg, nlohmann::json& r);

/// A film look tried for one run over the configured one (SimConfig::look): --look-file, then
/// --look over it.
struct LookOptions {
  std::string look;       ///< --look name=value[,name=value]
  std::string look_file;  ///< --look-file: the look's file form
};
void add_look_options(CLI::App* cmd, LookOptions& o);
/// Sets cfg.look to the configured look with the file's and the overrides' fields over it;
/// InputError naming the file, line or field that does not parse, ConfigError for a value out of
/// range.
void apply_look_options(const LookOptions& o, sim::SimConfig& cfg);

/// `clearbag sim render` (cmd_sim_render.cpp).
void add_sim_render_command(CLI::App& sim);
/// `clearbag lab realism` (cmd_sim_realism.cpp): simulated frames against the real recordings.
void add_sim_realism_command(CLI::App& lab);
/// `clearbag lab choices` (cmd_sim_choices.cpp): where the classical planner lands, real vs sim.
void add_sim_choices_command(CLI::App& lab);
/// `clearbag lab aims` (cmd_sim_aims.cpp): where a planner's best proposal lands, no physics.
void add_sim_aims_command(CLI::App& lab);
}  // namespace clearbag::cli
namespace clearbag::cli {
/// `clearbag sim trial`, `sweep`, `merge` (cmd_trials.cpp, module trials).
void add_trials_subcommands(CLI::App& sim);
/// `clearbag lab judge` (cmd_judge.cpp): sweep cells against the paper's real trial counts.
void add_sim_judge_command(CLI::App& sim);
/// `clearbag lab fit` (cmd_fit.cpp): a grid of parameter sets fitted to the paper's trial counts.
void add_sim_fit_command(CLI::App& lab);
/// A `clearbag sim sweep` of the pinch trials in `world` (the other settings at their defaults),
/// as that command runs it: config.json written (a resume into another world refused), trials
/// appended to sc.out_dir/trials.jsonl, the reports written. `model` is the learned planner's
/// model file ("" its default).
std::vector<trials::TrialOutcome> run_world_sweep(const trials::SweepConfig& sc,
                                                  const WorldOptions& world,
                                                  const std::string& cache,
                                                  const std::string& model = "");
}  // namespace clearbag::cli

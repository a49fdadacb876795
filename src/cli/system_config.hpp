#pragma once
/// The whole system's configuration: every module's settings in one validated structure with one
/// file form (JSON), what `clearbag config print` writes and `--config FILE` reads on every
/// command that runs the system (docs/config.md).
///
/// Sections (the file's top-level keys):
///   planners         {"classical": vision::ClassicalConfig, "border": vision::BorderConfig}
///   cell, executor, denoiser, kinematic_robot   control::ControlConfig (control_config_json.hpp)
///   pipeline         frame rate, time limits, reachability check (pipeline::PipelineConfig)
///   sim              the simulated world (sim::SimConfig, sim_config_json.hpp)   [with the sim]
///   trial            a simulated trial's camera, noise and judging (trials::SimTrialConfig)
/// A file holds any subset: what it gives replaces the defaults, the rest stays. An unknown key, a
/// value of the wrong type or out of range is a ConfigError (an InputError) naming the file and
/// the key's path.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clearbag/control/control_config.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/classical_config.hpp"
#ifdef CLEARBAG_HAVE_SIM
#include "clearbag/sim/sim_config.hpp"
#include "clearbag/trials/sim_trial.hpp"
#endif

namespace clearbag::cli {

struct SystemConfig {
  vision::ClassicalConfig classical;  ///< the classical planners (classical, -exact, -depth)
  vision::BorderConfig border;        ///< the border planner
  /// Robot cell, executor (PD controller inside), de-noiser, kinematic robot.
  control::ControlConfig control;
  /// Frame rate, perception and execution limits, reachability check. Its denoiser and executor
  /// are not its own: pipeline_config() takes them from `control`.
  pipeline::PipelineConfig pipeline;
#ifdef CLEARBAG_HAVE_SIM
  /// The simulated world. Its table height is the cell's (sim_trial_config() sets it), and bag,
  /// tips and seed are each run's.
  sim::SimConfig world;
  /// A simulated trial's own settings; its world and loop come from the sections above, its cache
  /// folder and step profiling from the command line.
  trials::SimTrialConfig trial;
#endif

  /// The pipeline's settings with the de-noiser and executor of `control`.
  pipeline::PipelineConfig pipeline_config() const;
  /// The "planners" section: what planners::PlannerOptions::settings takes.
  nlohmann::json planner_settings() const;
#ifdef CLEARBAG_HAVE_SIM
  /// A simulated trial's settings: `trial` with world (table at the cell's height) and loop.
  trials::SimTrialConfig sim_trial_config() const;
#endif
};

/// The section names, in the order `clearbag config print` documents them.
std::vector<std::string> system_config_sections();
/// Every field of c, by section.
nlohmann::json to_json(const SystemConfig& c);
/// The defaults with the JSON's fields over them, validated. Throws ConfigError naming the key's
/// path (unknown key, wrong type, value out of range).
SystemConfig system_config_from_json(const nlohmann::json& j);
/// The defaults for "", else the file `path` over them; every error names the file.
SystemConfig load_system_config(const std::string& path);
#ifdef CLEARBAG_HAVE_SIM
/// The simulated world of load_system_config(path), its table at the robot cell's height (bag,
/// tips and seed at their defaults: each run sets its own). What every command that builds a
/// World starts from.
sim::SimConfig load_world_config(const std::string& path);
#endif

}  // namespace clearbag::cli

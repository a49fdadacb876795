#pragma once
/// Grasp planners by name, for `clearbag detect` (and later `clearbag eval`, trials, ROS).
///
/// The classical planners register themselves in planner_registry.cpp. Another module adds its
/// own from a file of its CLI subfolder, e.g. src/cli/learn/planner_learned.cpp:
///
///     static const bool registered = clearbag::cli::register_planner(
///         "learned", "GraspNetSmall from --model FILE",
///         [](const clearbag::cli::PlannerOptions& o) { return make_learned_planner(o.model_path);
///         });
///
/// and `clearbag detect --planner learned --model FILE` works without touching cmd_detect.cpp.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::cli {

/// What the command line says about the planner to build.
struct PlannerOptions {
  std::string name = "classical";  ///< --planner
  std::string model_path;          ///< --model: weights for learned planners; empty = none
  std::string config_path;  ///< --config: a JSON file of the planner's config; empty = defaults
};

using PlannerFactory = std::function<std::unique_ptr<GraspPlanner>(const PlannerOptions&)>;

/// Registers a planner (call from a static initialiser). Returns true.
bool register_planner(const std::string& name, const std::string& description,
                      PlannerFactory factory);

/// Registered names, in registration order, with their descriptions.
std::vector<std::pair<std::string, std::string>> planner_names();

/// Builds the planner named in options. Throws InputError listing the known names for an unknown
/// one (and whatever the factory throws for a bad model or config file).
std::unique_ptr<GraspPlanner> make_planner(const PlannerOptions& options);

}  // namespace clearbag::cli

#pragma once
/// Every grasp planner of clearbag by name: one table that `clearbag detect`, the simulated trials
/// and the ROS vision node all build their planner from, so a planner added here (one row in
/// src/planners/planner_registry.cpp) runs everywhere, on the real robot too.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::planners {

/// What the caller says about the planner to build (the CLI's --planner/--model/--config, the
/// vision node's planner/planner_model/planner_config parameters).
struct PlannerOptions {
  std::string name = "classical";  ///< a name from planner_names()
  std::string model_path;          ///< weights of a learned planner; empty = its default model
  std::string config_path;  ///< JSON config of a classical or border planner; empty = defaults
  /// The system configuration's "planners" section ({"classical": .., "border": ..}; null = the
  /// defaults): each planner reads its own key, when config_path is empty. `clearbag --config`.
  nlohmann::json settings;
};

/// The planners this build has, in a stable order, with a one-line description each. `learned`
/// is listed only when module learn (LibTorch) is built.
std::vector<std::pair<std::string, std::string>> planner_names();

/// Builds the planner named in `options`. Throws InputError naming the planner and listing the
/// known names for an unknown one, naming the file for a bad model or config file, and for a model
/// given to a planner that takes none (or a config to one that reads its settings from its model).
std::unique_ptr<GraspPlanner> make_planner(const PlannerOptions& options);

}  // namespace clearbag::planners

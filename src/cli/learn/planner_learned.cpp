// Registers the learned planner for `clearbag detect --planner learned --model FILE` (module
// learn).
#include "clearbag/core/errors.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "planner_registry.hpp"

namespace clearbag::cli {
namespace {
const bool registered = register_planner(
    "learned",
    "clearbag's heatmap net (or the paper's) from --model FILE; default model trained at first use",
    [](const PlannerOptions& o) {
      if (!o.config_path.empty())
        throw InputError("--config " + o.config_path +
                         ": the learned planner takes its settings from the model file");
      return learn::make_learned_planner(o.model_path);
    });
}  // namespace
}  // namespace clearbag::cli

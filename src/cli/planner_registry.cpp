// Planners by name; the classical ones are registered here, other modules add theirs.
#include "planner_registry.hpp"

#include "clearbag/core/errors.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/classical_planner.hpp"

namespace clearbag::cli {

namespace {
struct Entry {
  std::string name, description;
  PlannerFactory factory;
};
std::vector<Entry>& registry() {
  static std::vector<Entry> entries;
  return entries;
}

std::unique_ptr<GraspPlanner> classical(const PlannerOptions& o) {
  if (!o.model_path.empty())
    throw InputError("--model " + o.model_path + ": planner '" + o.name +
                     "' takes no model (only learned planners do)");
  const vision::ClassicalConfig config = o.config_path.empty()
                                             ? vision::ClassicalConfig{}
                                             : vision::load_classical_config(o.config_path);
  return vision::make_classical_planner(o.name, config);
}

std::unique_ptr<GraspPlanner> border(const PlannerOptions& o) {
  if (!o.model_path.empty())
    throw InputError("--model " + o.model_path + ": planner 'border' takes no model (only learned planners do)");
  return std::make_unique<vision::BorderPlanner>(o.config_path.empty() ? vision::BorderConfig{}
                                                                       : vision::load_border_config(o.config_path));
}

const bool classical_registered = [] {
  register_planner("classical", "the paper's classical method, fast (default)", classical);
  register_planner("classical-exact", "the paper's classical steps literally (reference, slow)",
                   classical);
  register_planner("classical-depth", "classical, re-ranked by height above the table from depth",
                   classical);
  register_planner("border", "grasps across the bag's sealed border (holds with tape tips)", border);
  return true;
}();
}  // namespace

bool register_planner(const std::string& name, const std::string& description,
                      PlannerFactory factory) {
  registry().push_back({name, description, std::move(factory)});
  return true;
}

std::vector<std::pair<std::string, std::string>> planner_names() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : registry()) out.emplace_back(e.name, e.description);
  return out;
}

std::unique_ptr<GraspPlanner> make_planner(const PlannerOptions& options) {
  for (const auto& e : registry())
    if (e.name == options.name) return e.factory(options);
  std::string known;
  for (const auto& e : registry()) known += (known.empty() ? "" : ", ") + e.name;
  throw InputError("--planner " + options.name + ": unknown planner (known: " + known + ")");
}

}  // namespace clearbag::cli

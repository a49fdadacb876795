// The table of planners by name (see planner_registry.hpp). A plain table rather than
// self-registering static objects: those are dropped by the linker from static libraries.
#include "clearbag/planners/planner_registry.hpp"

#include <functional>

#include "clearbag/core/errors.hpp"
#include "clearbag/planners/image_centre_planner.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/classical_planner.hpp"
#ifdef CLEARBAG_PLANNERS_HAVE_LEARN
#include "clearbag/learn/learned_planner.hpp"
#endif

namespace clearbag::planners {

namespace {
using Factory = std::function<std::unique_ptr<GraspPlanner>(const PlannerOptions&)>;

struct Entry {
  std::string name, description;
  Factory make;
};

void require_no_model(const PlannerOptions& o) {
  if (!o.model_path.empty())
    throw InputError("model " + o.model_path + ": planner '" + o.name +
                     "' takes no model (only the learned planner does)");
}

/// The settings' key for this planner's config, or nullptr.
const nlohmann::json* setting(const PlannerOptions& o, const char* key) {
  if (o.settings.is_null()) return nullptr;
  if (!o.settings.is_object())
    throw InputError("planners: expected a JSON object, got " + o.settings.dump());
  const auto it = o.settings.find(key);
  return it == o.settings.end() ? nullptr : &*it;
}

std::unique_ptr<GraspPlanner> classical(const PlannerOptions& o) {
  require_no_model(o);
  vision::ClassicalConfig config;
  if (!o.config_path.empty())
    config = vision::load_classical_config(o.config_path);
  else if (const auto* s = setting(o, "classical"))
    config = vision::classical_config_from_json(*s, "planners.classical");
  return vision::make_classical_planner(o.name, config);
}

std::unique_ptr<GraspPlanner> border(const PlannerOptions& o) {
  require_no_model(o);
  vision::BorderConfig config;
  if (!o.config_path.empty())
    config = vision::load_border_config(o.config_path);
  else if (const auto* s = setting(o, "border"))
    config = vision::border_config_from_json(*s, "planners.border");
  return std::make_unique<vision::BorderPlanner>(config);
}

std::unique_ptr<GraspPlanner> image_centre(const PlannerOptions& o) {
  require_no_model(o);
  if (!o.config_path.empty())
    throw InputError("config " + o.config_path + ": planner 'image_centre' takes no config");
  return std::make_unique<ImageCentrePlanner>();
}

#ifdef CLEARBAG_PLANNERS_HAVE_LEARN
std::unique_ptr<GraspPlanner> learned(const PlannerOptions& o) {
  if (!o.config_path.empty())
    throw InputError("config " + o.config_path +
                     ": the learned planner takes its settings from its model file");
  return learn::make_learned_planner(o.model_path);
}
#endif

const std::vector<Entry>& table() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e{
        {"classical", "the paper's classical method, fast (default)", classical},
        {"classical-exact", "the paper's classical steps literally (reference, slow)", classical},
        {"classical-depth", "classical, re-ranked by height above the table from depth", classical},
        {"border", "grasps across the bag's sealed border", border},
        {"image_centre",
         "the image centre at angle 0: plumbing for node rates and latencies, not a grasp planner",
         image_centre},
    };
#ifdef CLEARBAG_PLANNERS_HAVE_LEARN
    e.push_back({"learned",
                 "clearbag's heatmap net (or the paper's) from a model file; default model trained "
                 "at first use",
                 learned});
#endif
    return e;
  }();
  return entries;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> planner_names() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : table()) out.emplace_back(e.name, e.description);
  return out;
}

std::unique_ptr<GraspPlanner> make_planner(const PlannerOptions& options) {
  for (const auto& e : table())
    if (e.name == options.name) return e.make(options);
  std::string known;
  for (const auto& e : table()) known += (known.empty() ? "" : ", ") + e.name;
  throw InputError("planner '" + options.name + "': unknown planner (known: " + known + ")");
}

}  // namespace clearbag::planners

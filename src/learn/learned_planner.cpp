#include "clearbag/learn/learned_planner.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/learn/model.hpp"
#include "clearbag/learn/trainer.hpp"

namespace clearbag::learn {

namespace fs = std::filesystem;

namespace {
class LearnedPlanner final : public GraspPlanner {
 public:
  explicit LearnedPlanner(GraspModel model) : model_(std::move(model)) {}

  PlanResult plan(const RgbdFrame& frame) override {
    const NetFrame net = to_net_frame(frame, "learned planner input");
    auto proposals = model_.predict(net);
    if (proposals.empty()) return PlanResult::none("no_peak");
    for (GraspProposal& p : proposals) {
      // Network pixels back to the frame's; the crop and resize keep axes, so angles are kept when
      // the scale is the same in u and v (as for the centre quarter of a 16:9 frame), and mapped
      // through the scales otherwise.
      p.uv_px = net.map.to_source(p.uv_px);
      if (net.map.sx != net.map.sy) {
        const double c = std::cos(p.theta_image_rad) * net.map.sx,
                     s = std::sin(p.theta_image_rad) * net.map.sy;
        p.theta_image_rad = wrap_half_turn(std::atan2(s, c));
      }
      p.stamp_s = frame.stamp_s;
    }
    map_proposals_to_world(frame, proposals);
    PlanResult r;
    r.proposals = std::move(proposals);
    return r;
  }

  std::string name() const override { return "learned"; }

 private:
  GraspModel model_;
};

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}
}  // namespace

std::string default_model_path() {
  if (const char* m = std::getenv("CLEARBAG_MODEL"); m && *m) return m;
  std::string cache = env_or("XDG_CACHE_HOME", "");
  if (cache.empty()) cache = (fs::path(env_or("HOME", ".")) / ".cache").string();
  return (fs::path(cache) / "clearbag" / "learned_heatmap.cbm").string();
}

std::string shipped_model_path() { return CLEARBAG_SHIPPED_MODEL; }

std::string default_training_data_dir() {
  return env_or("CLEARBAG_REAL_DATA_DIR", CLEARBAG_REAL_DATA_DIR_DEFAULT);
}

std::string ensure_default_model(const std::function<void(const std::string&)>& log,
                                 const LearnConfig& config) {
  const char* env_model = std::getenv("CLEARBAG_MODEL");
  if (!(env_model && *env_model) && fs::exists(shipped_model_path())) return shipped_model_path();
  const std::string path = default_model_path();
  if (fs::exists(path)) return path;
  const std::string data = default_training_data_dir();
  if (!fs::is_directory(data))
    throw InputError(
        path + ": no default model yet, and no data to train it from (" + data +
        " not found); train one with clearbag train --data DIR --out FILE and pass --model FILE");
  if (log)
    log("no default model at " + path + ": training the heatmap net on " + data +
        " sessions 0-6 (first use)");
  const auto train = make_labelled_set(read_sessions(data, parse_index_list("0-6")));
  const auto val = make_labelled_set(read_sessions(data, parse_index_list("7-8")));
  auto r = train_model(train, val, config);
  r.model.mutable_info().data_dir = data;
  r.model.save(path);
  if (log) log("wrote " + path);
  return path;
}

std::unique_ptr<GraspPlanner> make_learned_planner(const std::string& model_path) {
  const std::string path = model_path.empty() ? ensure_default_model() : model_path;
  return std::make_unique<LearnedPlanner>(GraspModel::load(path));
}

}  // namespace clearbag::learn

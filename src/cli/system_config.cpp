// The system configuration's file form (system_config.hpp): each section by its module's reader,
// the pipeline's and the trial's own fields by X-macro lists (core/json_config.hpp).
#include "system_config.hpp"

#include "clearbag/control/control_config_json.hpp"
#include "clearbag/core/json_config.hpp"
#ifdef CLEARBAG_HAVE_SIM
#include "clearbag/sim/sim_config_json.hpp"
#endif

namespace clearbag::cli {

namespace {

// clang-format off
#define CLEARBAG_PIPELINE_FIELDS(X) X(frame_rate_hz) X(max_perceive_s) X(max_execute_s)
#define CLEARBAG_REACHABILITY_FIELDS(X) \
  X(enabled) X(min_cluster_size) X(object_width_m) X(min_move_duration_s)
#define CLEARBAG_TRIAL_FIELDS(X) \
  X(pinch_renders) X(full_render_period_s) X(pinch_move_s) X(lifted_height_m)
#define CLEARBAG_SENSOR_NOISE_FIELDS(X) X(color_sigma) X(depth_sigma_m) X(depth_dropout)
#define CLEARBAG_COLLISION_FIELDS(X) X(arm_table_force_n) X(pad_table_force_n)
// clang-format on

/// The control module's sections, read together (the cell sets the executor's defaults).
constexpr const char* kControlSections[] = {"cell", "executor", "denoiser", "kinematic_robot"};

bool is_control_section(const std::string& key) {
  for (const char* s : kControlSections)
    if (key == s) return true;
  return false;
}

CLEARBAG_CONFIG_FLAT_JSON(read, write, pipeline::ReachabilityConfig, CLEARBAG_REACHABILITY_FIELDS)

void read(const nlohmann::json& j, const std::string& path, pipeline::PipelineConfig& c) {
  detail::read_config_keys(j, path, [&](const std::string& key, const nlohmann::json& value) {
    if (key == "reachability") {
      read(value, detail::field_path(path, key), c.reachability);
      return true;
    }
    CLEARBAG_PIPELINE_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    return false;
  });
}

nlohmann::json write(const pipeline::PipelineConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_PIPELINE_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["reachability"] = write(c.reachability);
  return j;
}

#ifdef CLEARBAG_HAVE_SIM
CLEARBAG_CONFIG_FLAT_JSON(read, write, sim::SensorNoiseConfig, CLEARBAG_SENSOR_NOISE_FIELDS)
CLEARBAG_CONFIG_FLAT_JSON(read, write, sim::CollisionLimits, CLEARBAG_COLLISION_FIELDS)

void read(const nlohmann::json& j, const std::string& path, trials::SimTrialConfig& c) {
  detail::read_config_keys(j, path, [&](const std::string& key, const nlohmann::json& value) {
    const std::string at = detail::field_path(path, key);
    if (key == "sensor_noise") read(value, at, c.sensor_noise);
    if (key == "collision") read(value, at, c.collision);
    if (key == "sensor_noise" || key == "collision") return true;
    CLEARBAG_TRIAL_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    return false;
  });
}

nlohmann::json write(const trials::SimTrialConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_TRIAL_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["sensor_noise"] = write(c.sensor_noise);
  j["collision"] = write(c.collision);
  return j;
}
#endif

}  // namespace

pipeline::PipelineConfig SystemConfig::pipeline_config() const {
  pipeline::PipelineConfig p = pipeline;
  p.denoiser = control.denoiser;
  p.executor = control.executor;
  return p;
}

nlohmann::json SystemConfig::planner_settings() const {
  return {{"classical", vision::to_json(classical)}, {"border", vision::to_json(border)}};
}

#ifdef CLEARBAG_HAVE_SIM
trials::SimTrialConfig SystemConfig::sim_trial_config() const {
  trials::SimTrialConfig t = trial;
  t.world = world;
  t.world.table_z_m = control.cell.table_z_m;
  t.loop = pipeline_config();
  return t;
}
#endif

std::vector<std::string> system_config_sections() {
  std::vector<std::string> s = {"planners"};
  for (const char* c : kControlSections) s.emplace_back(c);
  s.emplace_back("pipeline");
#ifdef CLEARBAG_HAVE_SIM
  s.emplace_back("sim");
  s.emplace_back("trial");
#endif
  return s;
}

nlohmann::json to_json(const SystemConfig& c) {
  nlohmann::json j = control::to_json(c.control);
  j["planners"] = c.planner_settings();
  j["pipeline"] = write(c.pipeline);
#ifdef CLEARBAG_HAVE_SIM
  j["sim"] = sim::to_json(c.world);
  j["trial"] = write(c.trial);
#endif
  return j;
}

SystemConfig system_config_from_json(const nlohmann::json& j) {
  SystemConfig c;
  nlohmann::json control = nlohmann::json::object();
  detail::read_config_keys(j, "", [&](const std::string& key, const nlohmann::json& value) {
    if (is_control_section(key)) {
      control[key] = value;
      return true;
    }
    if (key == "planners") {
      detail::read_config_keys(value, key, [&c](const std::string& k, const nlohmann::json& v) {
        if (k == "classical") c.classical = vision::classical_config_from_json(v, "planners." + k);
        if (k == "border") c.border = vision::border_config_from_json(v, "planners." + k);
        return k == "classical" || k == "border";
      });
      return true;
    }
    if (key == "pipeline") {
      read(value, key, c.pipeline);
      return true;
    }
#ifdef CLEARBAG_HAVE_SIM
    if (key == "sim") {
      sim::read_sim_config(value, key, c.world);
      return true;
    }
    if (key == "trial") {
      read(value, key, c.trial);
      return true;
    }
#endif
    return false;
  });
  c.control = control::control_config_from_json(control);
  c.pipeline_config().validate();
#ifdef CLEARBAG_HAVE_SIM
  c.sim_trial_config().validate();
#endif
  return c;
}

SystemConfig load_system_config(const std::string& path) {
  if (path.empty()) return SystemConfig{};
  return detail::load_json_config(path, "the configuration file", system_config_from_json);
}

#ifdef CLEARBAG_HAVE_SIM
sim::SimConfig load_world_config(const std::string& path) {
  return load_system_config(path).sim_trial_config().world;
}
#endif

}  // namespace clearbag::cli

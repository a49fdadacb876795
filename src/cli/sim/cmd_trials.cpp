// clearbag sim trial | sweep | merge | dataset: closed-loop grasp trials in the simulated world.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"
#include "clearbag/core/progress.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/trials/sim_dataset.hpp"
#include "clearbag/trials/sim_trial.hpp"
#include "clearbag/trials/sweep.hpp"
#include "commands.hpp"
#include "sim/cluster_cli.hpp"
#include "sim/sim_cli.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

using planners::make_planner;
using planners::PlannerOptions;

namespace {

namespace fs = std::filesystem;

constexpr const char* kLearnedPlanner = "learned";  // the planner that reads --model

std::vector<std::string> split_list(const std::string& s, const char* what) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  if (out.empty()) throw InputError(std::string(what) + ": empty list");
  return out;
}

/// Options shared by trial and sweep.
struct SimOptions {
  std::string fidelity = "pinch";
  std::string cache = "out/sim_cache";  ///< "" settles afresh; sweeps default to <out>/sim_cache
  CLI::Option* cache_option = nullptr;
  bool no_early = false;
  bool no_reachability =
      false;           ///< --no-reachability-check: execute the de-noiser's decision as it is
  std::string config;  ///< --config: the system configuration file (docs/config.md)
  std::string planner_config;      ///< --planner-config: a planner's JSON config (docs/vision.md)
  std::string model;               ///< --model: the learned planner's model file ("" = its default)
  bool profile_steps = false;      ///< --profile-steps: details.step_profile per executor phase
  WorldOptions world;              ///< bag size, h_min scale, solver numerics (sim_cli.hpp)
  double lift_duration_s = -1;     ///< --lift-duration-s (comparisons; default the executor's)
  double descend_duration_s = -1;  ///< --descend-duration-s (comparisons; default the executor's)
  double max_angular_speed_rad_s =
      -1;                            ///< --max-angular-speed (comparisons; default the executor's)
  double max_linear_speed_m_s = -1;  ///< --max-linear-speed (comparisons; default the executor's)
  /// --turn-before-carrying / --no-turn-before-carrying: ExecutorConfig::turn_before_carrying
  bool turn_before_carrying = control::ExecutorConfig{}.turn_before_carrying;
  CLI::Option* turn_option = nullptr;  ///< given: overrides the configuration's
};

void add_model_option(CLI::App* cmd, std::string& model) {
  cmd->add_option("--model", model,
                  "Model file of the learned planner (clearbag train --out; default: its default "
                  "model, docs/learn.md)")
      ->check(CLI::ExistingFile);
}

void add_sim_options(CLI::App* cmd, SimOptions& o) {
  cmd->add_option("--fidelity", o.fidelity,
                  "pinch (default: settled-bag frames, arm placed at the pre-grasp by IK) "
                  "or full (whole loop: camera stream, arm from q_neutral)")
      ->check(CLI::IsMember({"pinch", "full"}));
  o.cache_option =
      cmd->add_option("--cache", o.cache,
                      "Folder for settled bag states (default out/sim_cache; sweeps: "
                      "<out>/sim_cache; '' settles every trial "
                      "afresh). A cached state steps exactly like the fresh one (docs/trials.md)");
  cmd->add_flag("--no-early", o.no_early,
                "De-noiser waits for the whole 10 s window (the paper's rule)");
  cmd->add_flag("--no-reachability-check", o.no_reachability,
                "Execute the de-noiser's decision as it is (default: a kinematic dry run of the "
                "executor first, and the "
                "next cluster when the arm would not carry it through; docs/trials.md)");
  add_config_option(cmd, o.config);
  cmd->add_option("--planner-config", o.planner_config,
                  "JSON config file for the planner(s) (as clearbag detect --planner-config; "
                  "default: the --config file's planners section, else their defaults)");
  add_model_option(cmd, o.model);
  cmd->add_flag("--profile-steps", o.profile_steps,
                "Profile the execution per executor phase into details.step_profile (MuJoCo's "
                "timers, thread CPU, "
                "contacts, constraint rows, solver iterations; the physics is unchanged)");
  add_world_options(cmd, o.world, kAllWorldOptions);
  cmd->add_option("--lift-duration-s", o.lift_duration_s,
                  "ExecutorConfig::lift_duration_s: the lift's cubic (longer where the 0.15 m/s "
                  "peak-speed cap needs "
                  "it; default 5.5 s)")
      ->check(CLI::Range(0.5, 60.0));
  cmd->add_option("--descend-duration-s", o.descend_duration_s,
                  "ExecutorConfig::descend_duration_s: pre-grasp to grasp (default 2 s)")
      ->check(CLI::Range(0.5, 60.0));
  cmd->add_option(
         "--max-angular-speed", o.max_angular_speed_rad_s,
         "ExecutorConfig::max_angular_speed_rad_s: a move's peak yaw rate [rad/s] (default 0.45)")
      ->check(CLI::Range(0.05, 2.0));
  cmd->add_option("--max-linear-speed", o.max_linear_speed_m_s,
                  "ExecutorConfig::max_linear_speed_m_s: a move's peak speed [m/s] (default 0.15)")
      ->check(CLI::Range(0.02, 1.0));
  o.turn_option = cmd->add_flag(
      "--turn-before-carrying,!--no-turn-before-carrying", o.turn_before_carrying,
      "ExecutorConfig::turn_before_carrying: the grasp's half turn that leaves the lift "
      "at most a quarter "
      "turn (default on; off: the half turn nearest the arm's start; "
      "docs/design/episode_speed.md)");
}

/// The --config file's trial settings (the defaults without one), then the flags given.
trials::SimTrialConfig make_config(const SimOptions& o) {
  trials::SimTrialConfig c = load_system_config(o.config).sim_trial_config();
  c.cache_dir = o.cache;
  if (o.no_early) c.loop.denoiser.early_decision = false;
  if (o.no_reachability) c.loop.reachability.enabled = false;
  c.profile_steps = o.profile_steps;
  if (o.lift_duration_s > 0) c.loop.executor.lift_duration_s = o.lift_duration_s;
  if (o.descend_duration_s > 0) c.loop.executor.descend_duration_s = o.descend_duration_s;
  if (o.max_angular_speed_rad_s > 0)
    c.loop.executor.max_angular_speed_rad_s = o.max_angular_speed_rad_s;
  if (o.max_linear_speed_m_s > 0) c.loop.executor.max_linear_speed_m_s = o.max_linear_speed_m_s;
  if (o.turn_option && o.turn_option->count())
    c.loop.executor.turn_before_carrying = o.turn_before_carrying;
  apply_world_options(o.world, c.world);
  return c;
}

/// Planners by name; `config_path` (--planner-config) or else `settings` (the --config file's
/// planners section) is given to every planner of the run, and `model_path` (--model) to the
/// learned planner only, so that one matrix can hold both kinds.
trials::PlannerFactory cli_planners(const std::string& config_path = "",
                                    const std::string& model_path = "",
                                    const nlohmann::json& settings = nullptr) {
  return [config_path, model_path, settings](const std::string& name) {
    PlannerOptions po;
    po.name = name;
    po.config_path = config_path;
    po.settings = settings;
    if (name == kLearnedPlanner) po.model_path = model_path;
    return make_planner(po);
  };
}

/// Builds each planner once (an InputError names an unknown planner, a bad config or model file),
/// and refuses a --model that no planner of the run would read.
void check_planners(const std::vector<std::string>& names, const std::string& config_path = "",
                    const std::string& model_path = "", const nlohmann::json& settings = nullptr) {
  for (const auto& n : names) cli_planners(config_path, model_path, settings)(n);
  if (!model_path.empty() && std::find(names.begin(), names.end(), kLearnedPlanner) == names.end())
    throw InputError("--model " + model_path +
                     ": only the learned planner reads a model, and this run has none");
}

/// The --config file's planners section (null without one: the planners' defaults).
nlohmann::json planner_settings(const SimOptions& o) {
  return o.config.empty() ? nlohmann::json() : load_system_config(o.config).planner_settings();
}

/// FNV-1a (64 bit) of a file's bytes, in hex: which weights a sweep ran with, so that a resume
/// with another file under the same name is refused.
std::string file_fingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the model file");
  std::uint64_t h = kFnv1aOffsetBasis;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0)
    h = fnv1a(std::string_view(buf, static_cast<std::size_t>(in.gcount())), h);
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

nlohmann::json config_record(const SimOptions& o, const trials::SimTrialConfig& c) {
  nlohmann::json r = {{"fidelity", o.fidelity},
                      {"cache", o.cache},
                      {"planner_config", o.planner_config},
                      {"h_min_m", c.world.capture.h_min_m},
                      {"h_min_scale", o.world.h_min_scale},
                      {"early_decision", c.loop.denoiser.early_decision},
                      {"prefer_reachable", c.loop.reachability.enabled},
                      {"window_s", c.loop.denoiser.window_s},
                      {"frame_rate_hz", c.loop.frame_rate_hz},
                      {"pinch_renders", c.pinch_renders},
                      {"collision_pad_table_force_n", c.collision.pad_table_force_n}};
  if (c.profile_steps) r["profile_steps"] = true;  // only when on: other records stay as before
  // With a --config file: the whole configuration it gave, so a resume with another is refused.
  if (!o.config.empty()) r["system_config"] = to_json(load_system_config(o.config));
  if (!o.model.empty()) {  // only when given, as profile_steps
    r["model"] = o.model;
    r["model_fnv1a"] = file_fingerprint(o.model);
  }
  // The motion and the episode step change the outcomes: so a sweep folder says
  // which it ran with, and a resume with other settings is refused (check_resume_config).
  const auto& ex = c.loop.executor;
  r["executor_motion"] = {{"descend_duration_s", ex.descend_duration_s},
                          {"lift_duration_s", ex.lift_duration_s},
                          {"max_linear_speed_m_s", ex.max_linear_speed_m_s},
                          {"max_angular_speed_rad_s", ex.max_angular_speed_rad_s},
                          {"turn_before_carrying", ex.turn_before_carrying}};
  record_world_options(o.world, c.world, r);
  // After record_world_options, whose key holds the option as given (0 = the settling step).
  r["episode_timestep_s"] =
      c.world.episode_timestep_s > 0 ? c.world.episode_timestep_s : c.world.timestep_s;
  return r;
}

void add_trial(CLI::App& sim) {
  auto* cmd = sim.add_subcommand("trial",
                                 "One closed-loop grasp trial; prints the outcome record (JSON). "
                                 "Exit 0 success, 1 no grasp found, "
                                 "3 the grasp failed (or the simulation went unstable)");
  struct Opts {
    std::string planner = "classical", tips = "tape", bag = "crumpled", record;
    std::uint64_t seed = 0;
    SimOptions sim;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--planner", o->planner, "Planner name (see clearbag detect --list-planners)");
  cmd->add_option("--tips", o->tips, "rubber or tape")->check(CLI::IsMember({"rubber", "tape"}));
  cmd->add_option("--bag", o->bag, "flat or crumpled")->check(CLI::IsMember({"flat", "crumpled"}));
  cmd->add_option("--seed", o->seed, "Seed: bag state and sensor noise");
  cmd->add_option(
      "--record", o->record,
      "Write frame.png, overlay.png, clusters.png, strip.png, grasp.avi and outcome.json here");
  add_sim_options(cmd, o->sim);
  cmd->callback([o] {
    check_planners({o->planner}, o->sim.planner_config, o->sim.model, planner_settings(o->sim));
    const auto config = make_config(o->sim);
    // Parsed once here: the spec holds enums.
    const trials::TrialSpec spec{o->planner, trials::parse_tips(o->tips, "--tips"),
                                 trials::parse_bag(o->bag, "--bag"), o->seed,
                                 trials::parse_fidelity(o->sim.fidelity, "--fidelity")};
    trials::TrialRecording rec;
    rec.dir = o->record;
    const auto out = trials::run_sim_trial(
        spec, config, cli_planners(o->sim.planner_config, o->sim.model, planner_settings(o->sim)),
        rec);
    auto j = trials::to_json(out);
    j["config"] = config_record(o->sim, config);
    std::cout << j.dump(2) << "\n";
    exit_code() = out.success                                         ? kExitOk
                  : out.failure == trials::FailureMode::kNoGraspFound ? kExitNoGrasp
                                                                      : kExitFailure;
  });
}

bool parse_shard(const std::string& s, int& index, int& count) {
  const auto slash = s.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t a = 0, b = 0;
    index = std::stoi(s.substr(0, slash), &a);
    count = std::stoi(s.substr(slash + 1), &b);
    return a == slash && b == s.size() - slash - 1;
  } catch (const std::exception&) {
    return false;
  }
}

/// A sweep resumes into a folder only when the folder's trials were made with the same world,
/// planner settings and loop: the keys of config.json other than the matrix (planners, tips,
/// bags, n, first seed, shard) and where the cache lies must be equal. Mixing them would
/// average trials of different physics into one rate.
void check_resume_config(const fs::path& config_path, const nlohmann::json& now) {
  if (!fs::exists(config_path)) return;
  nlohmann::json before;
  try {
    std::ifstream in(config_path.string());
    before = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(config_path.string() + ": not a sweep config (" + e.what() +
                     "); use another --out");
  }
  static const std::set<std::string> matrix = {"planners",   "tips",  "bags",  "n",
                                               "first_seed", "shard", "cache", "profile_steps"};
  std::set<std::string> keys;
  for (const auto& [k, v] : before.items()) keys.insert(k);
  for (const auto& [k, v] : now.items()) keys.insert(k);
  for (const auto& k : keys) {
    if (matrix.count(k)) continue;
    const auto a = before.contains(k) ? before[k].dump() : std::string("(unset)");
    const auto b = now.contains(k) ? now[k].dump() : std::string("(unset)");
    if (a != b)
      throw InputError(config_path.string() + ": the trials there were made with " + k + " = " + a +
                       ", this run has " + b + "; resuming would mix them: use another --out");
  }
}

/// Writes the sweep folder's config.json, after refusing a resume into trials of another world.
void write_sweep_config(const SimOptions& sim, const trials::SimTrialConfig& config,
                        const trials::SweepConfig& sc, const std::string& shard) {
  fs::create_directories(sc.out_dir);
  auto rec = config_record(sim, config);
  rec["planners"] = sc.planners;
  std::vector<std::string> tips, bags;
  for (const auto t : sc.tips) tips.push_back(trials::to_string(t));
  for (const auto b : sc.bags) bags.push_back(trials::to_string(b));
  rec["tips"] = tips;
  rec["bags"] = bags;
  rec["n"] = sc.trials_per_cell;
  rec["first_seed"] = sc.first_seed;
  rec["shard"] = shard;
  check_resume_config(fs::path(sc.out_dir) / "config.json", rec);
  write_file_atomically((fs::path(sc.out_dir) / "config.json").string(), rec.dump(2) + "\n");
}

void add_sweep(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "sweep",
      "The results matrix planners x tips x bags x N seeds: parallel, resumable, shardable. Writes "
      "trials.jsonl, summary.json, summary.md, chart.png and config.json into --out");
  struct Opts {
    std::string planners = "classical", tips = "rubber,tape", bags = "flat,crumpled", shard = "0/1",
                out = "out/sweep";
    int n = 10, jobs = 1;
    std::uint64_t first_seed = 0;
    bool quiet = false;
    SimOptions sim;
    SlurmCli slurm;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--planners", o->planners, "Comma-separated planner names");
  cmd->add_option("--tips", o->tips, "Comma-separated: rubber, tape");
  cmd->add_option("--bag,--bags", o->bags, "Comma-separated: flat, crumpled");
  cmd->add_option("-n", o->n, "Trials (seeds) per cell")->check(CLI::Range(1, 1000000));
  cmd->add_option("--first-seed", o->first_seed,
                  "First seed (seeds first .. first + n - 1 in every cell)");
  cmd->add_option("--jobs", o->jobs, "Worker threads (each with its own MuJoCo world)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--shard", o->shard, "i/n: run only the trials whose matrix index % n == i");
  cmd->add_option("--out", o->out, "Output folder (a rerun resumes: finished trials are kept)");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  add_sim_options(cmd, o->sim);
  add_slurm_options(cmd, o->slurm);
  cmd->callback([o] {
    trials::SweepConfig sc;
    sc.planners = split_list(o->planners, "--planners");
    sc.tips.clear();
    for (const auto& t : split_list(o->tips, "--tips"))
      sc.tips.push_back(trials::parse_tips(t, "--tips"));
    sc.bags.clear();
    for (const auto& b : split_list(o->bags, "--bag"))
      sc.bags.push_back(trials::parse_bag(b, "--bag"));
    sc.trials_per_cell = o->n;
    sc.first_seed = o->first_seed;
    sc.fidelity = trials::parse_fidelity(o->sim.fidelity, "--fidelity");
    sc.jobs = o->jobs;
    if (!parse_shard(o->shard, sc.shard_index, sc.shard_count))
      throw InputError("--shard " + o->shard + ": expected i/n, e.g. 0/4");
    sc.out_dir = o->out;
    if (o->sim.cache_option && o->sim.cache_option->count() == 0)
      o->sim.cache =
          (fs::path(o->out) / "sim_cache").string();  // settled states beside the results
    sc.progress = !o->quiet;
    sc.validate();
    check_planners(sc.planners, o->sim.planner_config, o->sim.model, planner_settings(o->sim));
    const auto config = make_config(o->sim);
    write_sweep_config(o->sim, config, sc, o->shard);
    if (o->slurm.on) return submit_sweep_to_slurm(o->slurm, sc, o->sim.cache);
    const auto all = trials::run_sweep(
        sc,
        trials::make_sim_trial_function(
            config, cli_planners(o->sim.planner_config, o->sim.model, planner_settings(o->sim))));
    std::ifstream md((fs::path(sc.out_dir) / "summary.md").string());
    std::cout << md.rdbuf();
    std::cout << all.size() << " trials in " << sc.out_dir << "\n";
  });
}

void add_merge(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "merge", "Join the trials.jsonl of sweep folders (shards) and write the reports");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("out/sweep_merged");
  auto expect = std::make_shared<int>(0);
  cmd->add_option("dirs", *dirs, "Sweep folders")->required();
  cmd->add_option("--out", *out, "Output folder (default out/sweep_merged)");
  cmd->add_option("--expect", *expect,
                  "Exit 3 (after writing) unless the merge holds this many trials")
      ->check(CLI::Range(0, 100000000));
  cmd->callback([dirs, out, expect] {
    const auto all = trials::merge_sweeps(*dirs, *out);
    if (*expect > 0 && static_cast<int>(all.size()) != *expect) {
      std::cerr << "clearbag sim merge: " << all.size() << " trials, expected " << *expect
                << " (a shard is incomplete: resubmit it)\n";
      exit_code() = kExitFailure;
    }
    std::ifstream md((fs::path(*out) / "summary.md").string());
    std::cout << md.rdbuf();
    std::cout << all.size() << " trials merged into " << *out << "\n";
  });
}

void add_dataset(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "dataset",
      "Training data in the paper's npy format (64x36 data frames) with sim-verified labels: "
      "candidates "
      "tried from the saved settled state, the successful ones ranked (labels_K.json); resumable");
  auto c = std::make_shared<trials::DatasetConfig>();
  auto model = std::make_shared<std::string>();
  auto shard = std::make_shared<std::string>("0/1");
  auto quiet = std::make_shared<bool>(false);
  auto slurm = std::make_shared<SlurmCli>();
  auto world = std::make_shared<WorldOptions>();
  auto look = std::make_shared<LookOptions>();
  auto config = std::make_shared<std::string>();
  cmd->add_option("--n", c->n, "Samples (one settled bag each)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--first-seed", c->first_seed,
                  "First seed (default 1000, apart from the sweeps' seeds)");
  cmd->add_option("--out", c->out_dir, "Output folder (default out/dataset)");
  cmd->add_option("--bag", c->bags,
                  "flat, crumpled or mixed (default: even seeds flat, odd crumpled)")
      ->check(CLI::IsMember({"flat", "crumpled", "mixed"}));
  cmd->add_option("--tips", c->tips, "Tips the labels are verified with (default tape)")
      ->check(CLI::IsMember({"rubber", "tape"}));
  cmd->add_option("--planner", c->planner, "Planner proposing candidates (default classical)");
  add_model_option(cmd, *model);
  cmd->add_option("--candidates", c->max_candidates,
                  "Planner proposals tried per sample (plus the highest crease)")
      ->check(CLI::Range(0, 20));
  cmd->add_flag("--full-frames", c->full_frames, "Also write full_K.png (1280x720)");
  cmd->add_option("--cache", c->cache_dir, "Folder for settled bag states (default none)");
  cmd->add_option("--shard", *shard,
                  "i/n: make only the samples k with k % n == i (tasks may share --out)");
  cmd->add_flag("--quiet", *quiet, "No progress bar");
  add_world_options(cmd, *world, kBagGeometryOptions);
  add_config_option(cmd, *config);
  add_look_options(cmd, *look);
  add_slurm_options(cmd, *slurm);
  cmd->callback([c, model, shard, quiet, slurm, world, look, config] {
    c->world = load_world_config(*config);
    apply_world_options(*world, c->world);
    apply_look_options(*look, c->world);
    if (!parse_shard(*shard, c->shard_index, c->shard_count))
      throw InputError("--shard " + *shard + ": expected i/n, e.g. 0/4");
    check_planners({c->planner}, "", *model);
    if (slurm->on) return submit_dataset_to_slurm(*slurm, *c);
    ProgressBar bar(static_cast<std::size_t>(c->n), "dataset");
    int labelled = 0, tried = 0;
    const auto results = trials::make_sim_dataset(
        *c, cli_planners("", *model), [&](int done, int, const trials::DatasetSampleResult& r) {
          if (!*quiet) bar.update(static_cast<std::size_t>(done), "seed " + std::to_string(r.seed));
        });
    if (!*quiet) bar.finish();
    for (const auto& r : results) labelled += r.successes > 0 ? 1 : 0, tried += r.candidates;
    std::cout << results.size() << " samples, " << labelled
              << " with at least one sim-verified label, " << tried
              << " candidates tried (this run). Wrote " << c->out_dir << "\n";
  });
}

}  // namespace

std::vector<trials::TrialOutcome> run_world_sweep(const trials::SweepConfig& sc,
                                                  const WorldOptions& world,
                                                  const std::string& cache,
                                                  const std::string& model) {
  sc.validate();
  SimOptions o;
  o.cache = cache;
  o.world = world;
  o.model = model;
  check_planners(sc.planners, "", o.model);
  const auto config = make_config(o);
  write_sweep_config(o, config, sc, "0/1");
  return trials::run_sweep(sc, trials::make_sim_trial_function(config, cli_planners("", o.model)));
}

void add_trials_subcommands(CLI::App& sim) {
  add_trial(sim);
  add_sweep(sim);
  add_merge(sim);
  add_dataset(sim);
}

}  // namespace clearbag::cli

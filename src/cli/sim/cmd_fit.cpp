// clearbag lab fit: simulated trials at a grid of world parameters, fitted to the paper's counts.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/trials/fit.hpp"
#include "clearbag/trials/observations.hpp"
#include "clearbag/trials/sweep.hpp"
#include "commands.hpp"
#include "sim/fit_grid.hpp"
#include "sim/fit_report.hpp"
#include "sim/sim_cli.hpp"

namespace clearbag::cli {

namespace {

namespace fs = std::filesystem;

struct FitOptions {
  std::vector<std::string> grid;
  std::string out = "out/fit";
  std::string cache = "out/sim_cache";
  std::string observations = "results/paper_observations.json";
  std::string model;
  int n = 6, step = 2, jobs = 1;
  bool learned = false, report_only = false, quiet = false;
};

/// The classical planner's four cells of the paper in the point's folder; the learned planner's
/// tape + crumpled cell in its subfolder "learned".
std::vector<trials::SweepConfig> point_sweeps(const FitOptions& o, const fs::path& dir, int n) {
  trials::SweepConfig classical;
  classical.planners = {"classical"};
  classical.trials_per_cell = n;
  classical.jobs = o.jobs;
  classical.out_dir = dir.string();
  classical.progress = !o.quiet;
  std::vector<trials::SweepConfig> sweeps{classical};
  if (o.learned) {
    trials::SweepConfig learned = classical;
    learned.planners = {"learned"};
    learned.tips = {trials::Tips::kTape};
    learned.bags = {trials::Bag::kCrumpled};
    learned.out_dir = (dir / "learned").string();
    sweeps.push_back(learned);
  }
  return sweeps;
}

/// Reads a point's trials of seeds 0 .. n-1: every sweep folder of it that exists, its config
/// checked against the point's values.
FitPointTrials read_point(const std::vector<FitAxis>& axes, const FitPointSpec& spec,
                          const fs::path& dir, int n) {
  FitPointTrials p;
  p.spec = spec;
  for (const fs::path& d : {dir, dir / "learned"}) {
    if (!fs::is_regular_file(d / "trials.jsonl")) continue;
    if (fs::is_regular_file(d / "config.json")) {
      std::ifstream in((d / "config.json").string());
      nlohmann::json config;
      try {
        config = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw InputError((d / "config.json").string() + ": not JSON (" + e.what() + ")");
      }
      check_point_config(axes, spec, config, d.string());
    }
    for (auto& o : trials::read_trials((d / "trials.jsonl").string()))
      if (o.spec.seed < static_cast<std::uint64_t>(n)) p.outcomes.push_back(std::move(o));
  }
  if (p.outcomes.empty()) throw InputError("grid point folder " + dir.string() + ": no trials");
  p.cells = trials::summarize(p.outcomes);
  return p;
}

/// Fits what the folders hold and writes fit.json and fit.md into --out; returns the markdown.
std::string fit_and_report(const FitOptions& o, const std::vector<FitAxis>& axes,
                           const std::vector<FitPointSpec>& grid, int n) {
  const auto real = trials::load_observations(o.observations);
  std::vector<FitPointTrials> points;
  std::vector<std::vector<trials::CellSummary>> sim;
  for (const auto& spec : grid) {
    points.push_back(read_point(axes, spec, fs::path(o.out) / spec.folder, n));
    sim.push_back(points.back().cells);
  }
  const auto fit = trials::fit_grid(sim, real);
  const auto md = fit_report_markdown(axes, points, fit, real, o.observations);
  write_file_atomically((fs::path(o.out) / "fit.json").string(),
                        fit_report_json(axes, points, fit, o.observations).dump(2) + "\n");
  write_file_atomically((fs::path(o.out) / "fit.md").string(), md);
  return md;
}

void run_fit(const FitOptions& o) {
  std::vector<FitAxis> axes;
  for (const auto& g : o.grid) axes.push_back(parse_fit_axis(g));
  const auto grid = expand_fit_grid(axes);
  trials::load_observations(o.observations);  // a bad file fails before any trial runs
  fs::create_directories(o.out);
  if (!o.report_only) {
    // Rounds of `step` seeds over every point, so that a run stopped at any time leaves the
    // points within one round of each other, and the report of the rounds done.
    for (int n = std::min(o.step, o.n);; n = std::min(n + o.step, o.n)) {
      for (std::size_t i = 0; i < grid.size(); ++i) {
        std::cerr << "clearbag lab fit: point " << i + 1 << "/" << grid.size() << " ("
                  << grid[i].folder << "), seeds 0-" << n - 1 << "\n";
        WorldOptions world;
        apply_fit_point(axes, grid[i], world);
        for (const auto& sc : point_sweeps(o, fs::path(o.out) / grid[i].folder, n))
          run_world_sweep(sc, world, o.cache, o.model);
      }
      fit_and_report(o, axes, grid, n);
      if (n == o.n) break;
    }
  }
  std::cout << fit_and_report(o, axes, grid, o.n);
}

}  // namespace

void add_sim_fit_command(CLI::App& lab) {
  auto* cmd = lab.add_subcommand(
      "fit",
      "Simulated pinch trials in the paper's cells at a grid of world parameters, each point "
      "scored by the joint binomial likelihood and exact p-value of every real count; best "
      "point, consistent region and a leave-one-cell-out table into --out (fit.json, fit.md). "
      "Resumable: one sweep folder per point");
  auto o = std::make_shared<FitOptions>();
  cmd->add_option("--grid", o->grid,
                  "NAME=v1,v2,...: a parameter and its values (tape-fold-share, tape-seal-share, "
                  "h-min-scale, film-damping, as on clearbag sim sweep; tape-share sets both "
                  "tape shares to one value); repeat for a second axis")
      ->required();
  cmd->add_option("-n", o->n,
                  "Seeds per cell at every point (0 .. n-1; default 6); with --report-only the "
                  "seeds fitted")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--step", o->step,
                  "Seeds per round: every point gets `step` more seeds before any gets more "
                  "(default 2)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--jobs", o->jobs, "Worker threads per sweep")->check(CLI::Range(1, 256));
  cmd->add_option("--out", o->out, "Output folder: one sweep folder per point, fit.json, fit.md");
  cmd->add_option("--cache", o->cache, "Folder for settled bag states (default out/sim_cache)");
  cmd->add_option("--observations", o->observations,
                  "The real counts (default results/paper_observations.json)");
  cmd->add_flag("--learned", o->learned,
                "Also the learned planner's tape + crumpled cell (point folder/learned)");
  cmd->add_option("--model", o->model, "Model file of the learned planner (with --learned)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--report-only", o->report_only, "Run no trials: fit what the point folders hold");
  cmd->add_flag("--quiet", o->quiet, "No progress bars");
  cmd->callback([o] {
    try {
      run_fit(*o);
      exit_code() = kExitOk;
    } catch (const InputError& e) {
      std::cerr << "clearbag lab fit: " << e.what() << "\n";
      exit_code() = kExitBadInput;
    }
  });
}

}  // namespace clearbag::cli

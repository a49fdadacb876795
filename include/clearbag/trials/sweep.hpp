#pragma once
/// Sweeps: the results matrix (planners x tips x bags x seeds), run in parallel, deterministic per
/// seed, resumable, shardable, mergeable. The trial itself is a function handed in, so the sweep
/// machinery is independent of the simulator (and tested with a fake trial).

#include <functional>
#include <string>
#include <vector>

#include "clearbag/trials/outcome.hpp"
#include "clearbag/trials/stats.hpp"

namespace clearbag::trials {

struct SweepConfig {
  std::vector<std::string> planners{"classical"};
  std::vector<Tips> tips{Tips::kRubber, Tips::kTape};
  std::vector<Bag> bags{Bag::kFlat, Bag::kCrumpled};
  int trials_per_cell = 10;   ///< seeds first_seed .. first_seed + n - 1, the same in every cell
  std::uint64_t first_seed = 0;
  Fidelity fidelity = Fidelity::kPinch;
  int jobs = 1;               ///< worker threads (each worker owns its own simulator state)
  int shard_index = 0;        ///< run only specs whose index % shard_count == shard_index
  int shard_count = 1;
  std::string out_dir = "out/sweep";
  bool progress = true;       ///< progress bar on stderr

  /// Throws ConfigError naming the field.
  void validate() const;
};

/// All specs of the matrix in a fixed order (planner, tips, bag, seed), restricted to the shard.
std::vector<TrialSpec> expand_matrix(const SweepConfig& config);

/// Runs one trial. Must be safe to call from several threads at once (one simulator per call or per
/// thread), deterministic for a given spec, and report divergence as FailureMode::kUnstable.
using TrialFunction = std::function<TrialOutcome(const TrialSpec&)>;

/// Reads the outcomes in a trials.jsonl (missing file: none). A truncated last line (an
/// interrupted write) is ignored; any other malformed line throws InputError naming file and line.
std::vector<TrialOutcome> read_trials(const std::string& jsonl_path);

/// Runs every spec of the matrix that out_dir/trials.jsonl does not already hold, appending each
/// outcome as it finishes, then writes the reports (write_reports). Returns all outcomes of the
/// matrix (old and new), in the matrix's order. Trials start seed-major (all cells' seed s before
/// any seed s + 1), so a sweep interrupted at any point has every cell within one seed of the others.
std::vector<TrialOutcome> run_sweep(const SweepConfig& config, const TrialFunction& trial);

/// Writes summary.json (list of cells), summary.md (table with rates, Wilson intervals and failure
/// modes) and chart.png (bar chart with interval whiskers, like the paper's Fig. 5/6) into dir.
void write_reports(const std::string& dir, const std::vector<TrialOutcome>& outcomes);

/// Joins the trials.jsonl of several sweep folders (duplicates by key dropped, first wins) into
/// out_dir and writes the reports there.
std::vector<TrialOutcome> merge_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir);

}  // namespace clearbag::trials

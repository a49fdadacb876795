#pragma once
/// Sweeps: the results matrix (planners x tips x bags x seeds), run in parallel, deterministic per
/// seed, resumable, shardable, mergeable. The trial itself is a function handed in, so the sweep
/// machinery is independent of the simulator (and tested with a fake trial).

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "clearbag/trials/outcome.hpp"
#include "clearbag/trials/stats.hpp"

namespace clearbag::trials {

/// The matrix a sweep runs (planners x tips x bags x seeds), its parallelism, shard and output.
struct SweepConfig {
  std::vector<std::string> planners{"classical"};
  std::vector<Tips> tips{Tips::kRubber, Tips::kTape};
  std::vector<Bag> bags{Bag::kFlat, Bag::kCrumpled};
  int trials_per_cell = 10;  ///< seeds first_seed .. first_seed + n - 1, the same in every cell
  std::uint64_t first_seed = 0;
  Fidelity fidelity = Fidelity::kPinch;
  int jobs = 1;         ///< worker threads (each worker owns its own simulator state)
  int shard_index = 0;  ///< run only specs whose index % shard_count == shard_index
  int shard_count = 1;
  std::string out_dir = "out/sweep";
  bool progress = true;  ///< progress bar on stderr

  /// Throws ConfigError naming the field.
  void validate() const;
};

/// All specs of the matrix in a fixed order (planner, tips, bag, seed), restricted to the shard.
std::vector<TrialSpec> expand_matrix(const SweepConfig& config);

/// Runs one trial. Must be safe to call from several threads at once (one simulator per call or per
/// thread), deterministic for a given spec, and report divergence as FailureMode::kUnstable.
using TrialFunction = std::function<TrialOutcome(const TrialSpec&)>;

/// A trials.jsonl as read: its records, and where its last whole line ends.
struct TrialLog {
  std::vector<TrialOutcome> outcomes;  ///< every whole line's record, in file order
  std::size_t valid_bytes = 0;         ///< bytes up to and including the last whole line's '\n'
  std::size_t torn_tail_bytes = 0;  ///< bytes after it: a last line without '\n' (a killed append)
};

/// Parses the text of a trials.jsonl (`name` for messages). A last line without its '\n' is a
/// torn append and is no record (torn_tail_bytes); any whole line that is not a valid record
/// throws InputError naming `name` and the line number. Blank lines are skipped.
TrialLog parse_trials(std::string_view text, const std::string& name);
/// parse_trials of a file (missing file: an empty log); throws InputError naming it.
TrialLog read_trial_log(const std::string& jsonl_path);
/// read_trial_log(path).outcomes.
std::vector<TrialOutcome> read_trials(const std::string& jsonl_path);

/// Runs every spec of the matrix that out_dir/trials.jsonl does not already hold, appending each
/// outcome as it finishes (one write + fdatasync per line; a torn last line left by a kill is cut
/// away first and its trial rerun), then writes the reports (write_reports, each file atomically).
/// Returns all outcomes of the matrix (old and new), in the matrix's order. Trials start seed-major
/// (all cells' seed s before any seed s + 1), so a sweep interrupted at any point has every cell
/// within one seed of the others.
std::vector<TrialOutcome> run_sweep(const SweepConfig& config, const TrialFunction& trial);

/// Writes summary.json (list of cells), summary.md (table with rates, Wilson intervals and failure
/// modes) and chart.png (bar chart with interval whiskers, like the paper's Fig. 5/6) into dir.
void write_reports(const std::string& dir, const std::vector<TrialOutcome>& outcomes);

/// Joins the trials.jsonl of several sweep folders (duplicates by key dropped, first wins) into
/// out_dir and writes the reports there.
std::vector<TrialOutcome> merge_sweeps(const std::vector<std::string>& dirs,
                                       const std::string& out_dir);

}  // namespace clearbag::trials

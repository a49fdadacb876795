#pragma once
/// Slurm array jobs for sweeps and data sets (docs/cluster.md): each array task runs one shard of
/// the same command into a shared output folder, and a dependent job (afterok on the array) merges
/// or checks the result. Everything lands in <out>/slurm: the two batch scripts, submit.sh (which
/// submits both, and resubmits: finished trials are kept, so resubmission is resumption), the
/// tasks' logs and the job ids. Simulator-free: the caller builds the commands.
#include <string>
#include <vector>

namespace clearbag::trials {

/// What a user sets per submission (sbatch's own options, passed through).
struct SlurmOptions {
  int tasks = 0;                        ///< array size (0: the caller's default)
  int cpus_per_task = 1;                ///< --cpus-per-task; each task runs that many trial workers
  std::string partition;                ///< --partition ("" = the cluster's default)
  std::string time_limit;               ///< --time, e.g. 02:00:00 ("" = the partition's default)
  std::vector<std::string> extra_args;  ///< further sbatch arguments, to both jobs
  bool dry_run = false;                 ///< write the scripts, submit nothing
  /// Throws ConfigError naming the option.
  void validate() const;
};

/// One array job and its dependent job.
struct SlurmPlan {
  std::string name;  ///< job name prefix, e.g. clearbag-sweep
  std::string dir;   ///< <out>/slurm
  int tasks = 1;     ///< array indices 0 .. tasks - 1
  /// Shell line each array task runs; ${SLURM_ARRAY_TASK_ID} and ${SLURM_CPUS_PER_TASK} expand.
  std::string task_command;
  std::string final_command;  ///< shell line of the dependent job (merge / check)
};

/// The ids sbatch gave.
struct SlurmSubmission {
  std::string array_job_id, final_job_id;
};

/// Quotes `s` for a POSIX shell (single quotes).
std::string shell_quote(const std::string& s);

/// `args` without the options named in `with_value` (each with its value, as `--opt v` or
/// `--opt=v`) and in `flags`.
std::vector<std::string> strip_options(const std::vector<std::string>& args,
                                       const std::vector<std::string>& with_value,
                                       const std::vector<std::string>& flags);

/// Writes <dir>/array.sbatch, <dir>/final.sbatch and <dir>/submit.sh (each atomically). Returns
/// the path of submit.sh.
std::string write_slurm_scripts(const SlurmPlan& plan, const SlurmOptions& options);

/// Runs submit.sh: cancels the previous dependent job if one is recorded (a dependency on a
/// failed array never starts), submits the array (only `only_tasks` when not empty) and the
/// dependent job, records both ids in <dir>/array_job_id and <dir>/final_job_id. Throws
/// InputError with sbatch's message when submission fails.
SlurmSubmission submit_slurm(const SlurmPlan& plan, const std::vector<int>& only_tasks = {});

/// The lines printed after a submission: the ids, how to follow, resume and where the result is.
std::string slurm_follow_text(const SlurmPlan& plan, const SlurmSubmission& s,
                              const std::string& out_dir);

}  // namespace clearbag::trials

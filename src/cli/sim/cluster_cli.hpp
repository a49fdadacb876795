#pragma once
// `--slurm` on `clearbag sim sweep` and `clearbag sim dataset` (docs/cluster.md): the options,
// and the submission of an array job over shards plus its dependent merge / check job.
#include <CLI/CLI.hpp>
#include <string>

#include "clearbag/trials/sim_dataset.hpp"
#include "clearbag/trials/slurm.hpp"
#include "clearbag/trials/sweep.hpp"

namespace clearbag::cli {

struct SlurmCli {
  bool on = false;               ///< --slurm: submit instead of running here
  bool resubmit_failed = false;  ///< --resubmit-failed: only the tasks whose shard is incomplete
  trials::SlurmOptions options;
};

void add_slurm_options(CLI::App* cmd, SlurmCli& s);

/// Writes the scripts under <out>/slurm and submits (unless --slurm-dry-run). `sc` is the whole
/// matrix (shard 0/1); `cache_dir` the settled-state folder the tasks share.
void submit_sweep_to_slurm(const SlurmCli& s, const trials::SweepConfig& sc,
                           const std::string& cache_dir);
/// The same for `sim dataset`: tasks write their samples into the one output folder; the
/// dependent job is the dataset command without a shard (it finds every sample done, or makes
/// the missing ones, and reports).
void submit_dataset_to_slurm(const SlurmCli& s, const trials::DatasetConfig& c);

}  // namespace clearbag::cli

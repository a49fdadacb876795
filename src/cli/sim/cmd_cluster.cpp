// `--slurm` for `clearbag sim sweep` and `clearbag sim dataset`: the same command, run as a Slurm
// array job of shards into one output folder, with a dependent job that merges (docs/cluster.md).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "command_line.hpp"
#include "commands.hpp"
#include "sim/cluster_cli.hpp"

namespace clearbag::cli {

namespace fs = std::filesystem;

void add_slurm_options(CLI::App* cmd, SlurmCli& s) {
  auto* g = cmd->add_option_group("Slurm", "Run as a Slurm array job (docs/cluster.md)");
  g->add_flag("--slurm", s.on,
              "Submit to Slurm (sbatch) instead of running here: an array job, one shard per task, "
              "into --out, and "
              "a dependent job (afterok) that merges; prints the job ids");
  g->add_option("--slurm-tasks", s.options.tasks,
                "Array tasks (shards; default min(work items, 100))")
      ->check(CLI::Range(1, 100000));
  g->add_option("--slurm-cpus-per-task", s.options.cpus_per_task,
                "CPUs per task (sbatch --cpus-per-task; the task runs that many workers, each its "
                "own MuJoCo data)")
      ->check(CLI::Range(1, 256));
  g->add_option("--slurm-partition", s.options.partition, "sbatch --partition");
  g->add_option("--slurm-time", s.options.time_limit, "sbatch --time per task, e.g. 02:00:00");
  g->add_option("--slurm-arg", s.options.extra_args,
                "A further sbatch argument for both jobs, as --slurm-arg=--qos=low (repeatable)");
  g->add_flag("--slurm-dry-run", s.options.dry_run,
              "Write the batch scripts under <out>/slurm; submit nothing");
  g->add_flag("--resubmit-failed", s.resubmit_failed,
              "With --slurm: resubmit only the tasks whose shard is incomplete (killed, preempted, "
              "timed out), and "
              "the merge after them; finished work is kept");
}

namespace {

const std::vector<std::string> kSlurmValueOptions = {
    "--slurm-tasks", "--slurm-cpus-per-task", "--slurm-partition", "--slurm-time", "--slurm-arg"};
const std::vector<std::string> kSlurmFlags = {"--slurm", "--slurm-dry-run", "--resubmit-failed"};

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::canonical("/proc/self/exe", ec);
  return ec ? std::string("clearbag") : p.string();
}

/// The user's options after `sim <subcommand>`, without those the submission sets per task.
std::string passed_options(std::vector<std::string> with_value, std::vector<std::string> flags) {
  with_value.insert(with_value.end(), kSlurmValueOptions.begin(), kSlurmValueOptions.end());
  flags.insert(flags.end(), kSlurmFlags.begin(), kSlurmFlags.end());
  const auto& all = command_line();
  const std::vector<std::string> rest(all.size() > 2 ? all.begin() + 2 : all.end(), all.end());
  std::string line;
  for (const auto& a : trials::strip_options(rest, with_value, flags))
    line += " " + trials::shell_quote(a);
  return line;
}

/// The array size: as given, else min(items, 100); a resubmission must keep the first one.
int task_count(const SlurmCli& s, int items, const fs::path& dir) {
  const fs::path plan = dir / "plan.json";
  int tasks = s.options.tasks > 0 ? s.options.tasks : std::min(items, 100);
  tasks = std::min(tasks, items);
  if (fs::exists(plan)) {
    const auto j = nlohmann::json::parse(read_whole_file(plan.string()));
    const int before = j.at("tasks").get<int>();
    if (s.options.tasks > 0 && std::min(s.options.tasks, items) != before)
      throw InputError(plan.string() + ": this folder was submitted as " + std::to_string(before) +
                       " tasks; resubmit with --slurm-tasks " + std::to_string(before) +
                       " or use another --out");
    tasks = before;
  }
  return tasks;
}

void submit(const SlurmCli& s, trials::SlurmPlan& plan, int items,
            const std::vector<int>& incomplete, const std::string& out_dir) {
  write_slurm_scripts(plan, s.options);
  write_file_atomically((fs::path(plan.dir) / "plan.json").string(),
                        nlohmann::json{{"tasks", plan.tasks}, {"items", items}}.dump(2) + "\n");
  if (s.options.dry_run) {
    std::cout << "Wrote " << plan.dir << "/array.sbatch, final.sbatch and submit.sh (" << plan.tasks
              << " tasks, " << items << " items); submit with: bash " << plan.dir << "/submit.sh\n";
    return;
  }
  if (s.resubmit_failed && incomplete.empty()) {
    std::cout << "Every shard is complete; resubmitting task 0 (it finds its shard done) and the "
                 "merge after it.\n";
  } else if (s.resubmit_failed) {
    std::cout << "Resubmitting " << incomplete.size() << " of " << plan.tasks << " tasks:";
    for (int t : incomplete) std::cout << " " << t;
    std::cout << "\n";
  }
  // A full resubmission reruns every task; finished ones find nothing to do.
  std::vector<int> only = s.resubmit_failed ? incomplete : std::vector<int>{};
  if (s.resubmit_failed && incomplete.empty()) only = {0};  // task 0 finds its shard done at once
  const auto ids = trials::submit_slurm(plan, only);
  std::cout << trials::slurm_follow_text(plan, ids, out_dir);
}

}  // namespace

void submit_sweep_to_slurm(const SlurmCli& s, const trials::SweepConfig& whole,
                           const std::string& cache_dir) {
  if (whole.shard_count != 1)
    throw InputError("--slurm: the tasks are the shards; leave --shard out");
  const fs::path out = fs::absolute(whole.out_dir);
  const int items = static_cast<int>(trials::expand_matrix(whole).size());
  trials::SlurmPlan plan;
  plan.name = "clearbag-sweep";
  plan.dir = (out / "slurm").string();
  plan.tasks = task_count(s, items, plan.dir);
  const std::string exe = trials::shell_quote(self_exe());
  const std::string shards = trials::shell_quote((out / "shards").string());
  plan.task_command =
      "exec " + exe + " sim sweep" +
      passed_options({"--out", "--shard", "--jobs", "--cache"}, {"--quiet"}) +
      " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(plan.tasks) + "\" --out " + shards +
      "/\"${SLURM_ARRAY_TASK_ID}\" --cache " +
      trials::shell_quote(cache_dir.empty() ? "" : fs::absolute(cache_dir).string()) +
      " --jobs \"${SLURM_CPUS_PER_TASK:-1}\" --quiet";
  plan.final_command = "exec " + exe + " sim merge";
  for (int i = 0; i < plan.tasks; ++i) plan.final_command += " " + shards + "/" + std::to_string(i);
  plan.final_command +=
      " --out " + trials::shell_quote(out.string()) + " --expect " + std::to_string(items);
  std::vector<int> incomplete;
  for (int i = 0; i < plan.tasks; ++i) {
    trials::SweepConfig shard = whole;
    shard.shard_index = i, shard.shard_count = plan.tasks;
    std::set<std::string> have;
    for (const auto& o :
         trials::read_trials((out / "shards" / std::to_string(i) / "trials.jsonl").string()))
      have.insert(o.spec.key());
    for (const auto& spec : trials::expand_matrix(shard))
      if (!have.count(spec.key())) {
        incomplete.push_back(i);
        break;
      }
  }
  submit(s, plan, items, incomplete, out.string());
}

void submit_dataset_to_slurm(const SlurmCli& s, const trials::DatasetConfig& c) {
  if (c.shard_count != 1) throw InputError("--slurm: the tasks are the shards; leave --shard out");
  c.validate();
  const fs::path out = fs::absolute(c.out_dir);
  fs::create_directories(out);
  trials::SlurmPlan plan;
  plan.name = "clearbag-dataset";
  plan.dir = (out / "slurm").string();
  plan.tasks = task_count(s, c.n, plan.dir);
  const std::string exe = trials::shell_quote(self_exe());
  std::string common = passed_options({"--out", "--shard", "--cache"}, {"--quiet"}) + " --out " +
                       trials::shell_quote(out.string());
  if (!c.cache_dir.empty())
    common += " --cache " + trials::shell_quote(fs::absolute(c.cache_dir).string());
  plan.task_command = "exec " + exe + " sim dataset" + common +
                      " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(plan.tasks) +
                      "\" --quiet";
  plan.final_command = "exec " + exe + " sim dataset" + common + " --quiet";
  std::vector<int> incomplete;
  for (int i = 0; i < plan.tasks; ++i)
    for (int k = i; k < c.n; k += plan.tasks)
      if (!trials::dataset_sample_done(
              (out / ("labels_" + std::to_string(k) + ".json")).string())) {
        incomplete.push_back(i);
        break;
      }
  submit(s, plan, c.n, incomplete, out.string());
}

}  // namespace clearbag::cli

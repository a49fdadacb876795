#include "clearbag/trials/slurm.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

void SlurmOptions::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("slurm: " + what); };
  if (tasks < 0) bad("--slurm-tasks must be >= 1, got " + std::to_string(tasks));
  if (cpus_per_task < 1 || cpus_per_task > 256)
    bad("--slurm-cpus-per-task must be 1..256, got " + std::to_string(cpus_per_task));
  for (const auto& a : extra_args)
    if (a.find('\n') != std::string::npos) bad("--slurm-arg holds a line break: '" + a + "'");
  if (partition.find_first_of(" \n'\"") != std::string::npos)
    bad("--slurm-partition: '" + partition + "'");
  if (time_limit.find_first_of(" \n'\"") != std::string::npos)
    bad("--slurm-time: '" + time_limit + "'");
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> strip_options(const std::vector<std::string>& args,
                                       const std::vector<std::string>& with_value,
                                       const std::vector<std::string>& flags) {
  auto is_one_of = [](const std::string& a, const std::vector<std::string>& names, bool allow_eq) {
    for (const auto& n : names)
      if (a == n || (allow_eq && a.rfind(n + "=", 0) == 0)) return true;
    return false;
  };
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (is_one_of(a, flags, true)) continue;
    if (is_one_of(a, with_value, true)) {
      if (a.find('=') == std::string::npos) ++i;  // its value is the next argument
      continue;
    }
    out.push_back(a);
  }
  return out;
}

namespace {

std::string header(const SlurmPlan& p, const SlurmOptions& o, const std::string& suffix,
                   const std::string& log_pattern) {
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "#SBATCH --job-name=" << p.name << suffix << "\n";
  s << "#SBATCH --output=" << (fs::path(p.dir) / log_pattern).string() << "\n";
  s << "#SBATCH --open-mode=append\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time_limit.empty()) s << "#SBATCH --time=" << o.time_limit << "\n";
  for (const auto& a : o.extra_args) s << "#SBATCH " << a << "\n";
  return s.str();
}

/// Runs a shell command and returns its stdout; throws InputError with the output on failure.
std::string run_shell(const std::string& cmd) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) throw InputError("cannot run: " + cmd);
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  if (status != 0) throw InputError("slurm submission failed (" + cmd + "):\n" + out);
  return out;
}

std::string field(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + " ", 0) == 0) return line.substr(key.size() + 1);
  return "";
}

}  // namespace

std::string write_slurm_scripts(const SlurmPlan& p, const SlurmOptions& o) {
  o.validate();
  if (p.tasks < 1) throw ConfigError("slurm: the array needs at least one task");
  fs::create_directories(p.dir);
  std::ostringstream array;
  array << header(p, o, "", "task_%A_%a.log");
  array << "#SBATCH --array=0-" << p.tasks - 1 << "\n";
  array << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  array << "# One shard of the matrix per array task; a rerun of a task resumes its shard.\n";
  array << "set -euo pipefail\n";
  array << "echo \"task ${SLURM_ARRAY_TASK_ID} of job ${SLURM_ARRAY_JOB_ID} on $(hostname) at "
           "$(date -u +%FT%TZ)\"\n";
  array << p.task_command << "\n";
  std::ostringstream final_job;
  final_job << header(p, o, "-final", "final_%j.log");
  final_job << "#SBATCH --cpus-per-task=1\n";
  final_job << "# Runs once every array task has ended well (submit.sh: --dependency=afterok).\n";
  final_job << "set -euo pipefail\n";
  final_job << p.final_command << "\n";
  const std::string dir = shell_quote(fs::absolute(p.dir).string());
  std::ostringstream submit;
  submit << "#!/bin/bash\n"
         << "# Submits the array and, after it, the dependent job. Run it again to resubmit: "
            "finished\n"
         << "# trials and samples are kept, so a resubmitted task does only what is missing. "
            "Arguments go\n"
         << "# to the array's sbatch (e.g. --array=1,3 for those tasks only).\n"
         << "set -euo pipefail\n"
         << "dir=" << dir << "\n"
         << "if [[ -s \"$dir/final_job_id\" ]]; then scancel \"$(cat \"$dir/final_job_id\")\" "
            "2>/dev/null || true; fi\n"
         << "array=$(sbatch --parsable \"$@\" \"$dir/array.sbatch\")\n"
         << "array=${array%%;*}\n"
         << "final=$(sbatch --parsable --dependency=afterok:$array \"$dir/final.sbatch\")\n"
         << "final=${final%%;*}\n"
         << "echo \"$array\" > \"$dir/array_job_id\"\n"
         << "echo \"$final\" > \"$dir/final_job_id\"\n"
         << "echo \"array_job $array\"\n"
         << "echo \"final_job $final\"\n";
  write_file_atomically((fs::path(p.dir) / "array.sbatch").string(), array.str());
  write_file_atomically((fs::path(p.dir) / "final.sbatch").string(), final_job.str());
  const std::string submit_path = (fs::path(p.dir) / "submit.sh").string();
  write_file_atomically(submit_path, submit.str());
  fs::permissions(submit_path,
                  fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  return submit_path;
}

SlurmSubmission submit_slurm(const SlurmPlan& p, const std::vector<int>& only_tasks) {
  std::string cmd = "bash " + shell_quote((fs::path(p.dir) / "submit.sh").string());
  if (!only_tasks.empty()) {
    std::string list;
    for (int t : only_tasks) list += (list.empty() ? "" : ",") + std::to_string(t);
    cmd += " --array=" + list;
  }
  const std::string out = run_shell(cmd);
  SlurmSubmission s{field(out, "array_job"), field(out, "final_job")};
  if (s.array_job_id.empty() || s.final_job_id.empty())
    throw InputError("slurm submission: no job ids in sbatch's answer:\n" + out);
  return s;
}

std::string slurm_follow_text(const SlurmPlan& p, const SlurmSubmission& s,
                              const std::string& out_dir) {
  std::ostringstream t;
  t << "Submitted array job " << s.array_job_id << " (" << p.tasks << " tasks) and job "
    << s.final_job_id << " after it (afterok).\n"
    << "Follow:  squeue -j " << s.array_job_id << "," << s.final_job_id << "   sacct -j "
    << s.array_job_id << " --format=JobID,State,Elapsed,ExitCode\n"
    << "Logs:    " << (fs::path(p.dir) / ("task_" + s.array_job_id + "_<i>.log")).string() << ", "
    << (fs::path(p.dir) / ("final_" + s.final_job_id + ".log")).string() << "\n"
    << "Resume:  the same command with --resubmit-failed (or bash "
    << (fs::path(p.dir) / "submit.sh").string() << "): only missing work runs\n"
    << "Result:  " << out_dir << " once job " << s.final_job_id << " has ended\n";
  return t.str();
}

}  // namespace clearbag::trials

// `--slurm` on sim sweep and sim dataset without a cluster: the batch scripts it writes (one
// shard per array task, the merge after them), and --resubmit-failed against a stand-in sbatch
// that records its arguments, so that only the shards missing trials are resubmitted. The real
// cluster: tests/cluster/slurm_cluster_test.sh (ctest -L slurm).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/cli_run.hpp"

namespace fs = std::filesystem;
using clearbag::testing::CliRun;
using clearbag::testing::run_cli;

namespace {
bool have_sim() { return run_cli("sim --help").code == 0; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

/// A stand-in for sbatch and scancel: appends its arguments to calls.txt, answers job id 7 or 8.
fs::path fake_slurm(const fs::path& dir) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  const std::string log = (dir / "calls.txt").string();
  std::ofstream(bin / "sbatch") << "#!/bin/sh\necho sbatch \"$@\" >> " << log
                                << "\ncase \"$*\" in *dependency*) echo 8;; *) echo 7;; esac\n";
  std::ofstream(bin / "scancel") << "#!/bin/sh\necho scancel \"$@\" >> " << log << "\n";
  for (const char* f : {"sbatch", "scancel"})
    fs::permissions(bin / f, fs::perms::owner_all, fs::perm_options::add);
  return bin;
}

std::string record(int seed) {
  return "{\"planner\":\"border\",\"tips\":\"tape\",\"bag\":\"flat\",\"seed\":" +
         std::to_string(seed) + ",\"fidelity\":\"pinch\",\"success\":true,\"failure\":\"none\"}\n";
}
}  // namespace

TEST(SlurmCli, DryRunWritesAnArrayOfShardsAndAMergeThatExpectsTheWholeMatrix) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("slurm_dry");
  const auto out = dir / "sweep";
  const CliRun r =
      run_cli("sim sweep --planners border --tips tape --bag flat -n 4 --jobs 3 --quiet --out " +
              out.string() +
              " --slurm --slurm-tasks 2 --slurm-cpus-per-task 2 --slurm-partition batch "
              "--slurm-time 00:10:00 --slurm-arg=--qos=low --slurm-dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string array = slurp(out / "slurm" / "array.sbatch"),
                    merge = slurp(out / "slurm" / "final.sbatch");
  for (const char* line :
       {"#SBATCH --array=0-1", "#SBATCH --cpus-per-task=2", "#SBATCH --partition=batch",
        "#SBATCH --time=00:10:00", "#SBATCH --qos=low", "--shard \"${SLURM_ARRAY_TASK_ID}/2\"",
        "--jobs \"${SLURM_CPUS_PER_TASK:-1}\"", "'--planners' 'border'"})
    EXPECT_TRUE(has(array, line)) << line << " not in\n" << array;
  EXPECT_TRUE(has(array, (out / "shards").string() + "'/\"${SLURM_ARRAY_TASK_ID}\"")) << array;
  EXPECT_TRUE(has(array, "--cache '" + (out / "sim_cache").string() + "'")) << array;
  for (const char* gone : {"--slurm", "'--jobs' '3'", "--resubmit-failed"})
    EXPECT_FALSE(has(array, gone)) << gone;
  EXPECT_TRUE(has(merge, "sim merge '" + (out / "shards").string() + "'/0 '" +
                             (out / "shards").string() + "'/1"))
      << merge;
  EXPECT_TRUE(has(merge, "--expect 4")) << merge;
  EXPECT_FALSE(fs::exists(out / "trials.jsonl"));  // nothing ran here
  EXPECT_TRUE(fs::exists(out / "config.json"));
  fs::remove_all(dir);
}

TEST(SlurmCli, ResubmitFailedSubmitsOnlyTheShardsMissingTrialsAndANewMerge) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("slurm_resubmit");
  const auto out = dir / "sweep";
  const std::string env = "env PATH=" + fake_slurm(dir).string() + ":$PATH " + CLEARBAG_CLI;
  const std::string sweep =
      " sim sweep --planners border --tips tape --bag flat -n 6 --quiet --out " + out.string() +
      " --slurm";
  auto shell = [&](const std::string& args) {
    const std::string cmd = env + args + " > " + (dir / "o.txt").string() + " 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(shell(sweep + " --slurm-tasks 3"), 0) << slurp(dir / "o.txt");
  EXPECT_TRUE(has(slurp(dir / "o.txt"), "Submitted array job 7 (3 tasks) and job 8 after it"))
      << slurp(dir / "o.txt");
  // Shard i holds seeds i and i + 3. Shard 0 finished, shard 1 has one trial and a torn line, shard
  // 2 none.
  fs::create_directories(out / "shards" / "0");
  fs::create_directories(out / "shards" / "1");
  std::ofstream(out / "shards" / "0" / "trials.jsonl") << record(0) << record(3);
  std::ofstream(out / "shards" / "1" / "trials.jsonl") << record(1) << "{\"planner\":\"bor";
  fs::remove(dir / "calls.txt");
  ASSERT_EQ(shell(sweep + " --resubmit-failed"), 0)
      << slurp(dir / "o.txt");  // the folder keeps its 3 tasks
  const std::string calls = slurp(dir / "calls.txt");
  EXPECT_TRUE(has(slurp(dir / "o.txt"), "Resubmitting 2 of 3 tasks: 1 2")) << slurp(dir / "o.txt");
  EXPECT_TRUE(has(calls, "scancel 8")) << calls;  // the merge that waited on the failed array
  EXPECT_TRUE(has(calls, "--array=1,2")) << calls;
  EXPECT_TRUE(has(calls, "--dependency=afterok:7")) << calls;
  // Another array size than the folder was submitted with would reshard finished work.
  EXPECT_NE(shell(sweep + " --resubmit-failed --slurm-tasks 4"), 0);
  EXPECT_TRUE(has(slurp(dir / "o.txt"), "--slurm-tasks 3")) << slurp(dir / "o.txt");
  fs::remove_all(dir);
}

TEST(SlurmCli, DatasetDryRunShardsTheSamplesIntoTheOneFolder) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("slurm_dataset");
  const auto out = dir / "data";
  const CliRun r = run_cli("sim dataset --n 5 --out " + out.string() +
                           " --slurm --slurm-tasks 2 --slurm-dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string array = slurp(out / "slurm" / "array.sbatch"),
                    final_job = slurp(out / "slurm" / "final.sbatch");
  EXPECT_TRUE(has(array, "sim dataset")) << array;
  EXPECT_TRUE(has(array, "--shard \"${SLURM_ARRAY_TASK_ID}/2\"")) << array;
  EXPECT_TRUE(has(array, "--out '" + out.string() + "'")) << array;
  EXPECT_TRUE(has(final_job, "sim dataset")) << final_job;
  EXPECT_FALSE(has(final_job, "--shard")) << final_job;
  const CliRun bad =
      run_cli("sim dataset --n 5 --shard 1/2 --out " + out.string() + " --slurm --slurm-dry-run");
  EXPECT_EQ(bad.code, 2) << bad.err;
  fs::remove_all(dir);
}

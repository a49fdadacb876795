// A sweep or a data set killed with SIGKILL at any point and then resumed ends with exactly the
// records, summary and files of an uninterrupted run (docs/cluster.md, "Kill and resume"). The
// kills come from the process itself at named points (CLEARBAG_KILL_AT, core/durable_file.hpp)
// and from the test at a random time.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_run.hpp"

namespace fs = std::filesystem;
using clearbag::testing::run_cli;

namespace {

bool have_sim() { return run_cli("sim --help").code == 0; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs clearbag with CLEARBAG_KILL_AT=`kill_at` ("" = none); returns true when it died of SIGKILL.
bool run_killed_at(const std::string& kill_at, const std::string& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!kill_at.empty()) ::setenv("CLEARBAG_KILL_AT", kill_at.c_str(), 1);
    const std::string cmd =
        "exec " + std::string(CLEARBAG_CLI) + " " + args + " > " + log.string() + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

/// Starts clearbag, kills it with SIGKILL after `after` (or lets it finish first).
void run_killed_after(std::chrono::milliseconds after, const std::string& args,
                      const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(CLEARBAG_CLI) + " " + args + " > " + log.string() + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + after;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
}

/// A record without what is measured or depends on the cache's history: times and whether the
/// settled state came from the cache.
nlohmann::json strip_measured(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto& [k, v] : j.items()) {
      const bool measured = k == "wall_time_s" || k == "settled_from_cache" ||
                            (k.size() >= 6 && (k.compare(k.size() - 6, 6, "wall_s") == 0)) ||
                            (k.size() >= 5 && (k.compare(k.size() - 5, 5, "cpu_s") == 0));
      if (!measured) out[k] = strip_measured(v);
    }
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = strip_measured(v);
  return j;
}

/// trials.jsonl as key -> record (measured fields stripped); fails on a duplicate or torn line.
std::map<std::string, nlohmann::json> records(const fs::path& jsonl) {
  std::map<std::string, nlohmann::json> out;
  const std::string text = slurp(jsonl);
  EXPECT_TRUE(text.empty() || text.back() == '\n') << jsonl << " ends in a torn line";
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    const std::string key = j.at("planner").get<std::string>() + "/" +
                            j.at("tips").get<std::string>() + "/" + j.at("bag").get<std::string>() +
                            "/" + std::to_string(j.at("seed").get<int>());
    EXPECT_TRUE(out.emplace(key, strip_measured(j)).second)
        << "duplicate record " << key << " in " << jsonl;
  }
  return out;
}

std::size_t line_count(const fs::path& p) {
  const std::string t = slurp(p);
  return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
}

/// Two trials of a coarse film (5x5 particles a layer, ~4 s of CPU each): what is checked is that
/// the records are reproduced, not the grasp physics.
std::string sweep_args(const fs::path& out) {
  return "sim sweep --planners classical --tips tape --bag flat -n 2 --bag-nodes 5x5 --quiet "
         "--out " +
         out.string();
}

void expect_same_sweep(const fs::path& got, const fs::path& want) {
  EXPECT_EQ(records(got / "trials.jsonl"), records(want / "trials.jsonl"));
  EXPECT_EQ(slurp(got / "summary.json"), slurp(want / "summary.json"));
  EXPECT_EQ(slurp(got / "summary.md"), slurp(want / "summary.md"));
}

}  // namespace

// Killed while saving a settled state, while appending a record, between a finished trial and its
// record, and while writing summary.json, one after the other in the same folder: each resume
// keeps what was whole, cuts the torn line, never loads the torn state, and the end equals an
// uninterrupted run. Then a second folder killed at a random time and resumed.
TEST(KillResume, SweepKilledAtEachWritePointOrARandomTimeResumesToTheUninterruptedResult) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("kill_sweep");
  const fs::path ref = dir / "ref", k = dir / "killed";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_cli(sweep_args(ref)).code, 0);
  const auto ref_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);

  ASSERT_TRUE(run_killed_at("write:bag_*", sweep_args(k), dir / "1.log")) << slurp(dir / "1.log");
  EXPECT_EQ(line_count(k / "trials.jsonl"), 0u);
  for (const auto& e : fs::directory_iterator(k / "sim_cache"))  // only the torn temporary file
    EXPECT_NE(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  ASSERT_TRUE(run_killed_at("append@1", sweep_args(k), dir / "2.log")) << slurp(dir / "2.log");
  const std::string torn = slurp(k / "trials.jsonl");
  ASSERT_FALSE(torn.empty());
  EXPECT_NE(torn.back(), '\n') << "the kill left no torn line to test with";

  ASSERT_TRUE(run_killed_at("trial@2", sweep_args(k), dir / "3.log")) << slurp(dir / "3.log");
  EXPECT_EQ(records(k / "trials.jsonl").size(), 1u);

  ASSERT_TRUE(run_killed_at("write:summary.json", sweep_args(k), dir / "4.log"))
      << slurp(dir / "4.log");
  EXPECT_EQ(records(k / "trials.jsonl").size(), 2u);
  EXPECT_FALSE(fs::exists(k / "summary.json"));

  const auto last = run_cli(sweep_args(k));
  ASSERT_EQ(last.code, 0) << last.err;
  expect_same_sweep(k, ref);

  // Killed at a random time (whatever it was doing) on the way, then resumed: the same result.
  const fs::path r = dir / "random";
  std::mt19937 rng(std::random_device{}());
  const auto at =
      std::chrono::milliseconds(std::uniform_int_distribution<long>(100, ref_ms.count())(rng));
  std::cout << "[ kill ] after " << at.count() << " ms of a " << ref_ms.count() << " ms sweep\n";
  run_killed_after(at, sweep_args(r), dir / "random.log");
  ASSERT_EQ(run_cli(sweep_args(r)).code, 0);
  expect_same_sweep(r, ref);
  fs::remove_all(dir);
}

namespace {
std::string dataset_args(const fs::path& out) {
  return "sim dataset --n 2 --candidates 0 --bag flat --bag-nodes 5x5 --quiet --out " +
         out.string() + " --cache " +
         (out.parent_path() / (out.filename().string() + "_cache")).string();
}
/// Every file of a data set folder but the progress of a run: name -> bytes.
std::map<std::string, std::string> dataset_files(const fs::path& d) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_regular_file()) out[e.path().filename().string()] = slurp(e.path());
  return out;
}
}  // namespace

// The data set: killed while saving a settled state, between a sample's npy files and its labels,
// while writing a labels file, and at a random time; resumed, the folder holds the same files.
TEST(KillResume, DatasetKilledAtEachPointResumesToTheUninterruptedFiles) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("kill_dataset");
  const fs::path ref = dir / "ref", k = dir / "killed";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_cli(dataset_args(ref)).code, 0);
  const auto full =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  for (const std::string point : {"write:bag_*", "dataset_sample@1", "write:labels_1.json"}) {
    EXPECT_TRUE(run_killed_at(point, dataset_args(k), dir / "k.log"))
        << point << ": " << slurp(dir / "k.log");
    for (const auto& e : fs::directory_iterator(k))  // a labels file is whole or absent
      if (e.path().extension() == ".json" && e.path().filename().string().rfind("labels_", 0) == 0)
        EXPECT_NO_THROW(nlohmann::json::parse(slurp(e.path()))) << point << ": " << e.path();
  }
  std::mt19937 rng(std::random_device{}());
  const auto at =
      std::chrono::milliseconds(std::uniform_int_distribution<long>(100, full.count())(rng));
  std::cout << "[ kill ] after " << at.count() << " ms of a " << full.count() << " ms data set\n";
  run_killed_after(at, dataset_args(k), dir / "r.log");
  const auto last = run_cli(dataset_args(k));
  ASSERT_EQ(last.code, 0) << last.err;
  auto got = dataset_files(k), want = dataset_files(ref);
  for (auto* m : {&got, &want})
    for (auto it = m->begin(); it != m->end();)  // temporary files of killed writes are no output
      it = it->first.find(".tmp.") != std::string::npos ? m->erase(it) : std::next(it);
  EXPECT_EQ(got.size(), want.size());
  for (const auto& [name, bytes] : want) {
    ASSERT_TRUE(got.count(name)) << name << " missing after the resume";
    EXPECT_EQ(got[name] == bytes, true) << name << " differs from the uninterrupted run's";
  }
  fs::remove_all(dir);
}

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/stats.hpp"
#include "clearbag/trials/sweep.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::trials;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("clearbag_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A stand-in for the simulator: deterministic per spec, rubber better than tape.
TrialOutcome fake_trial(const TrialSpec& s) {
  TrialOutcome o;
  o.spec = s;
  const std::uint64_t h =
      (s.seed * 2654435761u + (s.tips == Tips::kRubber ? 17 : 3) + (s.bag == Bag::kFlat ? 5 : 11)) %
      100;
  const int threshold = s.tips == Tips::kRubber ? 80 : 30;
  o.success = static_cast<int>(h) < threshold;
  o.failure = o.success ? FailureMode::kNone : FailureMode::kSlippedWhileLifting;
  if (s.seed == 7 && s.tips == Tips::kTape) o.failure = FailureMode::kUnstable, o.success = false;
  o.grasp = GraspPose{{0.5, 0.1, -0.015}, 0.3};
  o.landed_on = "crease";
  o.wall_time_s = 0.001;
  return o;
}

SweepConfig small_config(const fs::path& dir) {
  SweepConfig c;
  c.planners = {"classical"};
  c.trials_per_cell = 12;
  c.out_dir = dir.string();
  c.progress = false;
  return c;
}

std::map<std::string, bool> by_key(const std::vector<TrialOutcome>& v) {
  std::map<std::string, bool> m;
  for (const auto& o : v) m[o.spec.key()] = o.success;
  return m;
}
}  // namespace

TEST(WilsonInterval, MatchesPublishedValues) {
  const auto a = wilson_interval(3, 9);
  EXPECT_NEAR(a.low, 0.1206, 1e-3);
  EXPECT_NEAR(a.high, 0.6458, 1e-3);
  const auto b = wilson_interval(0, 5);
  EXPECT_NEAR(b.low, 0.0, 1e-12);
  EXPECT_NEAR(b.high, 0.4345, 1e-3);
  const auto c = wilson_interval(5, 5);
  EXPECT_NEAR(c.low, 0.5655, 1e-3);
  EXPECT_NEAR(c.high, 1.0, 1e-12);
  const auto none = wilson_interval(0, 0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
}

TEST(Summarize, CountsUnstableApartFromFailures) {
  std::vector<TrialOutcome> v;
  for (std::uint64_t s = 0; s < 10; ++s)
    v.push_back(fake_trial({"classical", Tips::kTape, Bag::kFlat, s}));
  const auto cells = summarize(v);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].unstable, 1);
  EXPECT_EQ(cells[0].trials, 9);
  EXPECT_EQ(cells[0].failure_modes.count("unstable"), 0u);
  EXPECT_NEAR(cells[0].rate, static_cast<double>(cells[0].successes) / 9, 1e-12);
}

TEST(Sweep, SameSeedsGiveTheSameResultsWithOneOrTwoWorkers) {
  auto c1 = small_config(temp_dir("det1"));
  auto c2 = small_config(temp_dir("det2"));
  c2.jobs = 2;
  EXPECT_EQ(by_key(run_sweep(c1, fake_trial)), by_key(run_sweep(c2, fake_trial)));
  EXPECT_TRUE(fs::exists(fs::path(c1.out_dir) / "summary.json"));
  EXPECT_TRUE(fs::exists(fs::path(c1.out_dir) / "summary.md"));
  EXPECT_TRUE(fs::exists(fs::path(c1.out_dir) / "chart.png"));
  std::ifstream in(fs::path(c1.out_dir) / "summary.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.size(), 4u);
  for (const char* k :
       {"planner", "tips", "bag", "trials", "successes", "unstable", "rate", "ci_low", "ci_high"})
    EXPECT_TRUE(j[0].contains(k)) << k;
}

TEST(Sweep, ResumesWithoutRerunningFinishedTrials) {
  const auto dir = temp_dir("resume");
  auto c = small_config(dir);
  std::atomic<int> calls{0};
  auto interrupted = [&](const TrialSpec& s) {
    if (++calls > 20) throw std::runtime_error("interrupted");
    return fake_trial(s);
  };
  EXPECT_THROW(run_sweep(c, interrupted), std::runtime_error);
  // Simulate a crash in the middle of writing a line.
  std::ofstream(fs::path(dir) / "trials.jsonl", std::ios::app) << "{\"planner\": \"class";
  EXPECT_EQ(read_trials((fs::path(dir) / "trials.jsonl").string()).size(), 20u);
  std::atomic<int> second_calls{0};
  auto counting = [&](const TrialSpec& s) {
    ++second_calls;
    return fake_trial(s);
  };
  const auto all = run_sweep(c, counting);
  EXPECT_EQ(all.size(), 48u);
  EXPECT_EQ(second_calls.load(), 28);
  EXPECT_EQ(by_key(all), by_key(run_sweep(small_config(temp_dir("resume_ref")), fake_trial)));
}

// A trial that throws stops the sweep with an error naming that trial, of the same kind (bad input
// stays an InputError, which the CLI maps to exit code 2); the finished trials are kept.
TEST(Sweep, AFailingTrialStopsTheSweepWithItsKeyInTheMessage) {
  for (const bool input_error : {false, true}) {
    const auto dir = temp_dir(input_error ? "throws_input" : "throws");
    auto c = small_config(dir);
    auto failing = [&](const TrialSpec& s) {
      if (s.seed == 3 && s.tips == Tips::kTape && s.bag == Bag::kFlat) {
        if (input_error) throw InputError("state file is corrupt");
        throw std::runtime_error("MuJoCo error: Stack overflow");
      }
      return fake_trial(s);
    };
    try {
      run_sweep(c, failing);
      ADD_FAILURE() << "the sweep did not stop";
    } catch (const InputError& e) {
      EXPECT_TRUE(input_error) << e.what();
      EXPECT_NE(std::string(e.what()).find("trial classical/tape/flat/3: state file is corrupt"),
                std::string::npos)
          << e.what();
    } catch (const std::runtime_error& e) {
      EXPECT_FALSE(input_error) << e.what();
      EXPECT_NE(std::string(e.what()).find("trial classical/tape/flat/3: MuJoCo error"),
                std::string::npos)
          << e.what();
    }
    EXPECT_GT(read_trials((dir / "trials.jsonl").string()).size(), 0u)
        << "finished trials are kept";
  }
}

TEST(Sweep, InterruptedSweepHasEveryCellOnTheSameSeeds) {
  const auto dir = temp_dir("seed_major");
  auto c = small_config(dir);  // 4 cells x 12 seeds, one worker
  std::vector<TrialSpec> started;
  auto interrupted = [&](const TrialSpec& s) {
    if (started.size() == 10) throw std::runtime_error("deadline");
    started.push_back(s);
    return fake_trial(s);
  };
  EXPECT_THROW(run_sweep(c, interrupted), std::runtime_error);
  ASSERT_EQ(started.size(), 10u);
  for (std::size_t i = 1; i < started.size(); ++i) EXPECT_LE(started[i - 1].seed, started[i].seed);
  // 10 trials over 4 cells: seeds 0 and 1 in every cell, seed 2 in two of them.
  std::map<std::string, int> per_cell;
  for (const auto& o : read_trials((dir / "trials.jsonl").string()))
    ++per_cell[std::string(to_string(o.spec.tips)) + "/" + to_string(o.spec.bag)];
  ASSERT_EQ(per_cell.size(), 4u);
  for (const auto& [cell, n] : per_cell) {
    EXPECT_GE(n, 2) << cell;
    EXPECT_LE(n, 3) << cell;
  }
}

TEST(Sweep, MergedShardsEqualAnUnshardedRun) {
  const auto whole_dir = temp_dir("whole");
  const auto whole = run_sweep(small_config(whole_dir), fake_trial);
  std::vector<std::string> dirs;
  for (int i = 0; i < 3; ++i) {
    auto c = small_config(temp_dir("shard" + std::to_string(i)));
    c.shard_index = i;
    c.shard_count = 3;
    const auto part = run_sweep(c, fake_trial);
    EXPECT_EQ(part.size(), 16u);
    dirs.push_back(c.out_dir);
  }
  const auto merged_dir = temp_dir("merged");
  const auto merged = merge_sweeps(dirs, merged_dir.string());
  EXPECT_EQ(by_key(merged), by_key(whole));
  std::ifstream a(fs::path(merged_dir) / "summary.json"), b(whole_dir / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(a), nlohmann::json::parse(b));
}

TEST(Sweep, RejectsBadConfigurationNamingTheField) {
  auto c = small_config(temp_dir("bad"));
  {  // tips are parsed once, where they enter (the CLI): an unknown one is named there
    const std::string msg = clearbag::test::config_error([&] { parse_tips("velcro", "--tips"); });
    EXPECT_NE(msg.find("velcro"), std::string::npos) << "no ConfigError naming it: " << msg;
    EXPECT_NE(msg.find("--tips"), std::string::npos) << msg;
  }
  EXPECT_NE(clearbag::test::config_error([&] { parse_bag("folded", "--bag"); }).find("folded"),
            std::string::npos);
  EXPECT_NE(clearbag::test::config_error([&] { parse_fidelity("quick"); }).find("quick"),
            std::string::npos);
  c = small_config(temp_dir("bad"));
  c.shard_index = 3;
  c.shard_count = 3;
  EXPECT_THROW(expand_matrix(c), ConfigError);
}

TEST(OutcomeRecord, RoundTripsThroughJson) {
  const auto o = fake_trial({"learned", Tips::kRubber, Bag::kFlat, 42, Fidelity::kFull});
  const auto back = outcome_from_json(to_json(o));
  EXPECT_EQ(back.spec.key(), o.spec.key());
  EXPECT_EQ(back.spec.fidelity, Fidelity::kFull);
  // The record keeps the names that sweep folders and scripts read.
  EXPECT_EQ(to_json(o)["tips"], "rubber");
  EXPECT_EQ(to_json(o)["bag"], "flat");
  EXPECT_EQ(to_json(o)["fidelity"], "full");
  nlohmann::json bad_tips = to_json(o);
  bad_tips["tips"] = "velcro";
  EXPECT_THROW(outcome_from_json(bad_tips), InputError);
  EXPECT_EQ(back.success, o.success);
  EXPECT_EQ(back.failure, o.failure);
  ASSERT_TRUE(back.grasp);
  EXPECT_DOUBLE_EQ(back.grasp->theta_rad, 0.3);
  nlohmann::json broken = to_json(o);
  broken.erase("seed");
  EXPECT_THROW(outcome_from_json(broken), InputError);
}

// The record reader: a last line without '\n' is a torn append, never a record, even where it
// parses; whole lines before it are kept and valid_bytes ends after the last one.
TEST(TrialLog, ATornLastLineIsNoRecordAndValidBytesEndBeforeIt) {
  TrialOutcome o;
  o.spec = {"classical", Tips::kTape, Bag::kFlat, 3, Fidelity::kPinch};
  o.success = true;
  const std::string line = to_json(o).dump() + "\n";
  const TrialLog whole = parse_trials(line + line, "t.jsonl");
  EXPECT_EQ(whole.outcomes.size(), 2u);
  EXPECT_EQ(whole.valid_bytes, 2 * line.size());
  EXPECT_EQ(whole.torn_tail_bytes, 0u);
  for (std::size_t cut = 1; cut < line.size();
       ++cut) {  // every torn length, the full line without '\n' too
    const TrialLog torn = parse_trials(line + line.substr(0, cut), "t.jsonl");
    EXPECT_EQ(torn.outcomes.size(), 1u) << cut;
    EXPECT_EQ(torn.valid_bytes, line.size()) << cut;
    EXPECT_EQ(torn.torn_tail_bytes, cut) << cut;
  }
  EXPECT_NE(test::input_error([&] {
              parse_trials(line + "{\"planner\": 1}\n" + line, "t.jsonl");
            }).find("t.jsonl: line 2"),
            std::string::npos);
  EXPECT_NE(test::input_error([&] { parse_trials("not json\n", "t.jsonl"); }).find("line 1"),
            std::string::npos);
  EXPECT_TRUE(parse_trials("", "t.jsonl").outcomes.empty());
}

// A resume cuts a torn last line away before appending, so the file stays one record per line.
TEST(Sweep, ResumeTruncatesATornLastLineBeforeAppending) {
  const auto dir = temp_dir("torn_resume");
  auto c = small_config(dir);
  auto interrupted = [calls = std::make_shared<std::atomic<int>>(0)](const TrialSpec& s) {
    if (++*calls > 5) throw std::runtime_error("interrupted");
    return fake_trial(s);
  };
  c.jobs = 1;
  EXPECT_THROW(run_sweep(c, interrupted), std::runtime_error);
  const auto jsonl = fs::path(dir) / "trials.jsonl";
  std::ofstream(jsonl, std::ios::app)
      << "{\"planner\": \"classical\", \"tips\": \"tape\"}";  // parses, no '\n'
  run_sweep(c, fake_trial);
  std::ifstream in(jsonl);
  int lines = 0;
  for (std::string l; std::getline(in, l);) {
    ++lines;
    EXPECT_NO_THROW(outcome_from_json(nlohmann::json::parse(l))) << l;
  }
  EXPECT_EQ(lines, 48);
}

// A sweep process killed with SIGKILL at random times, again and again, then resumed: every
// trial once, one whole record per line, the same results as an uninterrupted run.
TEST(Sweep, KilledAtRandomTimesAndResumedHoldsEveryTrialOnce) {
  const auto dir = temp_dir("random_kills");
  auto c = small_config(dir);
  c.jobs = 2;
  auto slow = [](const TrialSpec& s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
    return fake_trial(s);
  };
  std::mt19937 rng(12345);
  for (int round = 0; round < 15; ++round) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        run_sweep(c, slow);
      } catch (...) {
      }
      ::_exit(0);
    }
    std::this_thread::sleep_for(
        std::chrono::microseconds(std::uniform_int_distribution<int>(0, 30000)(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  const auto all = run_sweep(c, fake_trial);
  EXPECT_EQ(by_key(all), by_key(run_sweep(small_config(temp_dir("random_kills_ref")), fake_trial)));
  std::ifstream in(fs::path(dir) / "trials.jsonl");
  std::set<std::string> keys;
  for (std::string l; std::getline(in, l);)
    EXPECT_TRUE(keys.insert(outcome_from_json(nlohmann::json::parse(l)).spec.key()).second)
        << "twice: " << l;
  EXPECT_EQ(keys.size(), 48u);
}

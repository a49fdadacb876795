// clearbag lab judge: a sweep folder's cells against the real observations, as a user runs it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_run.hpp"

namespace {

using clearbag::testing::cli_temp_dir;
using clearbag::testing::run_cli;

/// A trials.jsonl of `n` classical + tape + flat trials, `successes` of them successful.
void write_sweep(const std::filesystem::path& dir, int n, int successes) {
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / "trials.jsonl");
  for (int i = 0; i < n; ++i)
    out << nlohmann::json{{"planner", "classical"},
                          {"tips", "tape"},
                          {"bag", "flat"},
                          {"seed", i},
                          {"success", i < successes},
                          {"failure", i < successes ? "none" : "missed"}}
               .dump()
        << "\n";
}

/// The binary is built without the simulator where MuJoCo is missing.
bool have_sim() { return run_cli("sim --help").code == 0; }

}  // namespace

TEST(JudgeCli, ASimulationThatHoldsWhereThePaperNeverDidIsRejected) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("judge_reject");
  write_sweep(dir / "sweep", 20, 20);
  const std::string obs = std::string(CLEARBAG_SOURCE_DIR) + "/results/paper_observations.json";
  const auto r =
      run_cli("lab judge " + (dir / "sweep").string() + " --observations " + obs + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("cells").size(), 1u);
  EXPECT_EQ(j.at("cells")[0].at("real_successes"), 0);
  EXPECT_EQ(j.at("cells")[0].at("sim_successes"), 20);
  EXPECT_TRUE(j.at("rejected_at_5pct").get<bool>());
  EXPECT_EQ(j.at("unmatched").size(), 4u);  // the paper's other four cells have no trials here
}

TEST(JudgeCli, ASimulationThatRarelyHoldsIsNotRejected) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("judge_accept");
  write_sweep(dir / "sweep", 20, 1);
  const std::string obs = std::string(CLEARBAG_SOURCE_DIR) + "/results/paper_observations.json";
  const auto r = run_cli("lab judge " + (dir / "sweep").string() + " --observations " + obs);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("not rejected at 5 %"), std::string::npos) << r.out;
}

TEST(JudgeCli, AMissingObservationsFileIsABadInputNamingIt) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("judge_missing");
  write_sweep(dir / "sweep", 2, 1);
  const auto r =
      run_cli("lab judge " + (dir / "sweep").string() + " --observations /nonexistent/obs.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/obs.json"), std::string::npos) << r.err;
  const auto none = run_cli("lab judge " + (dir / "no_such_sweep").string());
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no_such_sweep"), std::string::npos) << none.err;
}

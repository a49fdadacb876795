// clearbag lab fit on precomputed grid-point folders (--report-only: no physics), as a user runs
// it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using clearbag::testing::cli_temp_dir;
using clearbag::testing::run_cli;

/// A grid point's sweep folder: the classical planner's four cells, `n` trials each, with the
/// given successes per cell; every other failure of crumpled + tape slips while lifting, the
/// others slip while closing. config.json records the tape fold share as `clearbag sim sweep` does.
void write_point(const fs::path& dir, double share, int n, int rubber_flat, int rubber_crumpled,
                 int tape_flat, int tape_crumpled) {
  fs::create_directories(dir);
  std::ofstream(dir / "config.json") << nlohmann::json{{"tape_fold_force_share", share}}.dump();
  std::ofstream out(dir / "trials.jsonl");
  const std::vector<std::tuple<std::string, std::string, int>> cells{
      {"rubber", "flat", rubber_flat},
      {"rubber", "crumpled", rubber_crumpled},
      {"tape", "flat", tape_flat},
      {"tape", "crumpled", tape_crumpled}};
  for (const auto& [tips, bag, successes] : cells)
    for (int i = 0; i < n; ++i) {
      const bool ok = i < successes;
      const bool lifting = tips == "tape" && bag == "crumpled" && i % 2 == 1;
      const std::string mode = lifting ? "slipped_while_lifting" : "slipped_while_closing";
      out << nlohmann::json{{"planner", "classical"},
                            {"tips", tips},
                            {"bag", bag},
                            {"seed", i},
                            {"success", ok},
                            {"failure", ok ? "none" : mode},
                            {"landed_on", "edge"}}
                 .dump()
          << "\n";
    }
}

bool have_sim() { return run_cli("sim --help").code == 0; }

std::string observations() {
  return std::string(CLEARBAG_SOURCE_DIR) + "/results/paper_observations.json";
}

}  // namespace

TEST(FitCli, ReportOnlyFitsTheFoldersAndRejectsThePointWhereTapeHoldsOnFlatBags) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("fit_report");
  // Point 0 is near the paper (tape rarely holds); point 1 holds tape on flat bags every time.
  write_point(dir / "tape-fold-share_0.01", 0.01, 8, 8, 8, 0, 3);
  write_point(dir / "tape-fold-share_0.02", 0.02, 8, 8, 8, 8, 8);
  const auto r = run_cli("lab fit --grid tape-fold-share=0.01,0.02 -n 8 --report-only --out " +
                         dir.string() + " --observations " + observations());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Consistent region"), std::string::npos) << r.out;
  std::ifstream in(dir / "fit.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("best"), 0);
  EXPECT_EQ(j.at("consistent"), nlohmann::json::array({0}));
  EXPECT_EQ(j.at("cells").size(), 4u);
  EXPECT_EQ(j.at("unfitted"), nlohmann::json::array({"learned/tape/crumpled"}));
  EXPECT_EQ(j.at("hold_out").size(), 4u);
  // Crumpled + tape's 2 slips of 6 real failures is a term: 5 successes and 1 slip term.
  EXPECT_EQ(j.at("points")[0].at("terms").size(), 5u);
  EXPECT_TRUE(j.at("landings_same_at_every_point").get<bool>());
  EXPECT_TRUE(fs::is_regular_file(dir / "fit.md"));
  // -n fits the seeds 0 .. n-1 only.
  const auto four = run_cli("lab fit --grid tape-fold-share=0.01,0.02 -n 4 --report-only --out " +
                            dir.string() + " --observations " + observations());
  ASSERT_EQ(four.code, 0) << four.err;
  std::ifstream in4(dir / "fit.json");
  const auto j4 = nlohmann::json::parse(in4);
  for (const auto& c : j4.at("points")[0].at("sim_cells")) EXPECT_EQ(c.at("trials"), 4) << c;
}

TEST(FitCli, AFolderMadeWithAnotherValueIsABadInputNamingIt) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("fit_mismatch");
  write_point(dir / "tape-fold-share_0.01", 0.015, 2, 2, 2, 0, 1);
  const auto r = run_cli("lab fit --grid tape-fold-share=0.01 --report-only --out " + dir.string() +
                         " --observations " + observations());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tape-fold-share_0.01/config.json"), std::string::npos) << r.err;
}

TEST(FitCli, AnUnknownParameterOrAMissingPointIsABadInputNamingIt) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("fit_bad");
  const auto unknown = run_cli("lab fit --grid friction=1,2 --report-only --out " + dir.string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("friction"), std::string::npos) << unknown.err;
  const auto missing = run_cli("lab fit --grid h-min-scale=1 --report-only --out " + dir.string() +
                               " --observations " + observations());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("h-min-scale_1"), std::string::npos) << missing.err;
}

TEST(FitCli, TapeShareSetsTheFoldAndTheSealShareAndStandsBesideNeither) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = cli_temp_dir("fit_tape_share");
  const auto point = dir / "tape-share_0.02";
  write_point(point, 0.02, 2, 2, 2, 0, 1);
  const std::string fit = "lab fit --grid tape-share=0.02 -n 2 --report-only --observations " +
                          observations() + " --out " + dir.string();
  // The folder records the fold's share only: the seal's is missing.
  const auto no_seal = run_cli(fit);
  EXPECT_EQ(no_seal.code, 2);
  EXPECT_NE(no_seal.err.find("no tape_seal_force_share"), std::string::npos) << no_seal.err;
  std::ofstream(point / "config.json")
      << nlohmann::json{{"tape_fold_force_share", 0.02}, {"tape_seal_force_share", 0.03}}.dump();
  const auto other_seal = run_cli(fit);
  EXPECT_EQ(other_seal.code, 2);
  EXPECT_NE(other_seal.err.find("tape_seal_force_share = 0.03"), std::string::npos)
      << other_seal.err;
  std::ofstream(point / "config.json")
      << nlohmann::json{{"tape_fold_force_share", 0.02}, {"tape_seal_force_share", 0.02}}.dump();
  const auto both = run_cli(fit);
  EXPECT_EQ(both.code, 0) << both.err;
  const auto beside = run_cli("lab fit --grid tape-share=0.02 --grid tape-seal-share=0.01 " +
                              std::string("--report-only --out ") + dir.string());
  EXPECT_EQ(beside.code, 2);
  EXPECT_NE(beside.err.find("both set a tape share"), std::string::npos) << beside.err;
}

// The real observations file and the exact tests that judge a model against it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/observations.hpp"

namespace ct = clearbag::trials;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

double choose(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

}  // namespace

TEST(Observations, TheCommittedFileHoldsThePapersFiveCellsAsCounts) {
  const auto cells =
      ct::load_observations(std::string(CLEARBAG_SOURCE_DIR) + "/results/paper_observations.json");
  ASSERT_EQ(cells.size(), 5u);
  int trials = 0, successes = 0;
  for (const auto& c : cells) {
    trials += c.trials;
    successes += c.successes;
    EXPECT_FALSE(c.source.empty()) << c.planner << "/" << c.tips << "/" << c.bag;
  }
  EXPECT_EQ(trials, 5 + 5 + 5 + 9 + 11);
  EXPECT_EQ(successes, 5 + 5 + 0 + 3 + 6);
  EXPECT_EQ(cells[2].tips, "tape");
  EXPECT_EQ(cells[2].bag, "flat");
  EXPECT_EQ(cells[2].successes, 0);
  EXPECT_FALSE(cells[2].good_choices.has_value());  // the paper gives no count there
  ASSERT_TRUE(cells[3].slipped_lifting.has_value());
  EXPECT_EQ(*cells[3].slipped_lifting, 2);
}

TEST(Observations, AnInconsistentCountIsRefusedNamingTheField) {
  const auto path = write_temp(
      "clearbag_bad_obs.json",
      R"({"cells":[{"planner":"classical","tips":"tape","bag":"flat","trials":5,"successes":6}]})");
  try {
    ct::load_observations(path);
    FAIL() << "accepted 6 successes of 5 trials";
  } catch (const clearbag::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("successes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cells[0]"), std::string::npos) << e.what();
  }
  const auto slips = write_temp(
      "clearbag_bad_slips.json",
      R"({"cells":[{"planner":"c","tips":"t","bag":"b","trials":9,"successes":3,"slipped_lifting":7}]})");
  EXPECT_THROW(ct::load_observations(slips), clearbag::InputError);
  EXPECT_THROW(ct::load_observations("/nonexistent/obs.json"), clearbag::InputError);
}

TEST(Observations, BinomialLogPmfMatchesTheProductFormula) {
  for (int n = 0; n <= 12; ++n)
    for (int k = 0; k <= n; ++k)
      for (double p : {0.1, 0.37, 0.5, 0.93}) {
        const double direct = choose(n, k) * std::pow(p, k) * std::pow(1 - p, n - k);
        EXPECT_NEAR(std::exp(ct::binomial_log_pmf(k, n, p)), direct, 1e-12)
            << n << " " << k << " " << p;
      }
  EXPECT_EQ(ct::binomial_log_pmf(0, 5, 0.0), 0.0);
  EXPECT_TRUE(std::isinf(ct::binomial_log_pmf(1, 5, 0.0)));
  EXPECT_THROW(ct::binomial_log_pmf(6, 5, 0.5), clearbag::InputError);
}

TEST(Observations, FisherExactMatchesHandComputedTables) {
  // Tea tasting [[3, 1], [1, 3]]: tables x = 0..4 have probabilities 1, 16, 36, 16, 1 over 70.
  EXPECT_NEAR(ct::fisher_exact_two_sided(3, 1, 1, 3), 34.0 / 70.0, 1e-12);
  // A model holding 20 of 20 against 0 of 3 real: only the observed table is that extreme.
  EXPECT_NEAR(ct::fisher_exact_two_sided(20, 0, 0, 3), 1.0 / choose(23, 3), 1e-12);
  EXPECT_NEAR(ct::fisher_exact_two_sided(2, 2, 2, 2), 1.0, 1e-12);
}

TEST(Observations, ExactJointPValueEqualsABruteForceOverTwoCells) {
  const std::vector<ct::BinomialTerm> terms = {{1, 5, 0.3}, {7, 9, 0.6}};
  auto pmf = [](int k, int n, double p) {
    return choose(n, k) * std::pow(p, k) * std::pow(1 - p, n - k);
  };
  const double observed = pmf(1, 5, 0.3) * pmf(7, 9, 0.6);
  double expected = 0;
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; b <= 9; ++b) {
      const double l = pmf(a, 5, 0.3) * pmf(b, 9, 0.6);
      if (l <= observed * (1 + 1e-9)) expected += l;
    }
  EXPECT_NEAR(ct::exact_joint_p_value(terms), expected, 1e-12);
  // One fair cell of 5 observed at 0: only 0 and 5 are that unlikely, 2/32.
  EXPECT_NEAR(ct::exact_joint_p_value({{0, 5, 0.5}}), 2.0 / 32.0, 1e-12);
  // The most likely outcome cannot be rejected.
  EXPECT_NEAR(ct::exact_joint_p_value({{5, 10, 0.5}}), 1.0, 1e-12);
}

TEST(Observations, ASealThatAlwaysHoldsIsRejectedByTheTapeFlatCell) {
  // 20 of 20 simulated edge holds, against the paper's 0 of 5 with tape on flat bags.
  const double p = ct::jeffreys_rate(20, 20);
  EXPECT_GT(p, 0.97);
  EXPECT_LT(p, 1.0);
  EXPECT_LT(ct::exact_joint_p_value({{0, 5, p}}), 1e-6);
  // A model at the observed rate of every cell fits.
  EXPECT_GT(ct::exact_joint_p_value({{0, 5, ct::jeffreys_rate(0, 50)}, {3, 9, 1.0 / 3}}), 0.5);
}

TEST(Observations, JudgeMatchesCellsAndAddsTheSlipTermWhereThePaperCountsIt) {
  std::vector<ct::CellSummary> sim(2);
  sim[0].planner = "classical", sim[0].tips = "tape", sim[0].bag = "crumpled";
  sim[0].trials = 30, sim[0].successes = 10;
  sim[0].failure_modes["slipped_while_lifting"] = 7;
  sim[0].failure_modes["missed"] = 13;
  sim[1].planner = "border", sim[1].tips = "tape", sim[1].bag = "flat";
  sim[1].trials = 20, sim[1].successes = 20;
  ct::ObservedCell real;
  real.planner = "classical", real.tips = "tape", real.bag = "crumpled";
  real.trials = 9, real.successes = 3, real.slipped_lifting = 2;
  ct::ObservedCell flat = real;
  flat.bag = "flat", flat.trials = 5, flat.successes = 0, flat.slipped_lifting.reset();
  const auto j = ct::judge(sim, {real, flat});
  ASSERT_EQ(j.cells.size(), 1u);
  ASSERT_EQ(j.unmatched.size(), 1u);  // no classical/tape/flat trials in the simulation
  EXPECT_EQ(j.unmatched[0].bag, "flat");
  const auto& c = j.cells[0];
  EXPECT_DOUBLE_EQ(c.p_sim, ct::jeffreys_rate(10, 30));
  ASSERT_TRUE(c.slip_share_sim.has_value());
  EXPECT_DOUBLE_EQ(*c.slip_share_sim, ct::jeffreys_rate(7, 20));
  const double joint = ct::exact_joint_p_value({{3, 9, c.p_sim}, {2, 6, *c.slip_share_sim}});
  EXPECT_DOUBLE_EQ(j.joint_p_value, joint);
  EXPECT_FALSE(j.rejected());
  EXPECT_EQ(ct::to_json(j).at("cells").size(), 1u);
}

// The grid fit's arithmetic (trials/fit.hpp) against independent references: the likelihood and
// the exact p-value by brute force on small tables, and a fit to counts drawn from a known point.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/fit.hpp"

namespace ct = clearbag::trials;

namespace {

/// n choose k as a product, in doubles: exact for the small n used here.
double choose(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

double pmf(int k, int n, double p) {
  return choose(n, k) * std::pow(p, k) * std::pow(1 - p, n - k);
}

ct::ObservedCell real_cell(const std::string& tips, const std::string& bag, int trials,
                           int successes, std::optional<int> slipped = std::nullopt) {
  ct::ObservedCell c;
  c.planner = "classical";
  c.tips = tips;
  c.bag = bag;
  c.trials = trials;
  c.successes = successes;
  c.slipped_lifting = slipped;
  return c;
}

ct::CellSummary sim_cell(const std::string& tips, const std::string& bag, int trials, int successes,
                         int slipped_lifting = 0) {
  ct::CellSummary c;
  c.planner = "classical";
  c.tips = tips;
  c.bag = bag;
  c.trials = trials;
  c.successes = successes;
  if (slipped_lifting > 0) c.failure_modes["slipped_while_lifting"] = slipped_lifting;
  if (trials - successes - slipped_lifting > 0)
    c.failure_modes["slipped_while_closing"] = trials - successes - slipped_lifting;
  return c;
}

double jeffreys(int k, int n) { return (k + 0.5) / (n + 1.0); }

}  // namespace

TEST(Fit, JointLogLikelihoodIsTheLogOfTheProductOfEveryTermsBinomialProbability) {
  // Two cells, the second with a slip count: three terms.
  const std::vector<ct::ObservedCell> real{real_cell("tape", "flat", 5, 1),
                                           real_cell("tape", "crumpled", 9, 3, 2)};
  const std::vector<ct::CellSummary> sim{sim_cell("tape", "flat", 6, 2),
                                         sim_cell("tape", "crumpled", 8, 5, 1)};
  const auto terms = ct::fit_terms(sim, real, {"classical/tape/flat", "classical/tape/crumpled"});
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[2].count, "slipped_lifting");
  EXPECT_EQ(terms[2].term.trials, 6);  // the real failures
  const double brute = pmf(1, 5, jeffreys(2, 6)) * pmf(3, 9, jeffreys(5, 8)) *
                       pmf(2, 6, jeffreys(1, 3));  // 1 slip of the 3 simulated failures
  EXPECT_NEAR(ct::joint_log_likelihood(terms), std::log(brute), 1e-10);
}

TEST(Fit, ConsistentPointsAreThoseWhoseBruteForceJointPValueReachesFivePercent) {
  const std::vector<ct::ObservedCell> real{real_cell("tape", "flat", 5, 0),
                                           real_cell("tape", "crumpled", 6, 2)};
  std::vector<std::vector<ct::CellSummary>> grid;
  for (int k = 0; k <= 10; k += 2)  // simulated rates from low to high in both cells
    grid.push_back({sim_cell("tape", "flat", 10, k), sim_cell("tape", "crumpled", 10, k)});
  const auto fit = ct::fit_grid(grid, real);
  ASSERT_EQ(fit.points.size(), grid.size());
  std::vector<std::size_t> consistent;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double p = jeffreys(static_cast<int>(2 * i), 10);
    const double observed = pmf(0, 5, p) * pmf(2, 6, p);
    double p_value = 0;  // every joint outcome at most as likely as the observed one
    for (int a = 0; a <= 5; ++a)
      for (int b = 0; b <= 6; ++b)
        if (pmf(a, 5, p) * pmf(b, 6, p) <= observed * (1 + 1e-9))
          p_value += pmf(a, 5, p) * pmf(b, 6, p);
    EXPECT_NEAR(fit.points[i].p_value, p_value, 1e-9) << "point " << i;
    if (p_value >= 0.05) consistent.push_back(i);
  }
  EXPECT_EQ(fit.consistent, consistent);
  EXPECT_FALSE(consistent.empty());
  EXPECT_LT(consistent.size(), grid.size());  // the table does reject some points
  EXPECT_EQ(fit.best, 1u);                    // 2 of 10 is nearest to the real 2 of 11
}

TEST(Fit, AFitToCountsDrawnFromAKnownGridPointRecoversIt) {
  // Five points with well separated rates in two cells, simulated precisely; real counts of 150
  // trials per cell drawn from point 3's rates.
  std::vector<std::vector<ct::CellSummary>> grid;
  for (int i = 0; i < 5; ++i)
    grid.push_back({sim_cell("tape", "flat", 1000, 100 + 150 * i),
                    sim_cell("rubber", "flat", 1000, 850 - 150 * i)});
  std::mt19937 rng(7);
  int recovered = 0, consistent = 0;
  const int draws = 20;
  for (int d = 0; d < draws; ++d) {
    std::binomial_distribution<int> a(150, jeffreys(550, 1000)), b(150, jeffreys(400, 1000));
    const std::vector<ct::ObservedCell> real{real_cell("tape", "flat", 150, a(rng)),
                                             real_cell("rubber", "flat", 150, b(rng))};
    const auto fit = ct::fit_grid(grid, real);
    recovered += fit.best == 3 ? 1 : 0;
    for (auto i : fit.consistent) consistent += i == 3 ? 1 : 0;
  }
  EXPECT_EQ(recovered, draws);
  EXPECT_GE(consistent, draws - 3);  // the true point is rejected in about 5 % of draws
}

TEST(Fit, LeaveOneCellOutPredictsTheHeldOutCellByTheBestPointOfTheOthers) {
  // Cell flat prefers point 0, cell crumpled point 2: without flat the fit picks 2, and flat is
  // predicted by point 2's flat rate.
  const std::vector<ct::ObservedCell> real{real_cell("tape", "flat", 5, 0),
                                           real_cell("tape", "crumpled", 9, 8)};
  std::vector<std::vector<ct::CellSummary>> grid{
      {sim_cell("tape", "flat", 10, 0), sim_cell("tape", "crumpled", 10, 2)},
      {sim_cell("tape", "flat", 10, 5), sim_cell("tape", "crumpled", 10, 5)},
      {sim_cell("tape", "flat", 10, 9), sim_cell("tape", "crumpled", 10, 9)}};
  const auto fit = ct::fit_grid(grid, real);
  ASSERT_EQ(fit.hold_out.size(), 2u);
  const auto& flat = fit.hold_out[0];
  EXPECT_EQ(flat.real.bag, "flat");
  EXPECT_EQ(flat.best_point, 2u);
  EXPECT_EQ(flat.sim_successes, 9);
  EXPECT_NEAR(flat.p_predicted, jeffreys(9, 10), 1e-12);
  EXPECT_FALSE(flat.inside);  // 0 of 5 at a rate of 0.86 is outside its 95 % range
  EXPECT_LT(flat.p_value, 0.05);
  EXPECT_NEAR(flat.p_value, pmf(0, 5, jeffreys(9, 10)), 1e-12);  // the least likely outcome
  const auto& crumpled = fit.hold_out[1];
  EXPECT_EQ(crumpled.best_point, 0u);
  EXPECT_EQ(crumpled.sim_successes, 2);
}

TEST(Fit, CentralRangeOfABinomialMatchesItsCumulativeSums) {
  for (const int n : {5, 9, 11})
    for (const double p : {0.05, 0.3, 0.5, 0.86}) {
      const auto r = ct::binomial_central_range(n, p);
      double below_low = 0, up_to_high = 0;
      for (int k = 0; k < r.low; ++k) below_low += pmf(k, n, p);
      for (int k = 0; k <= r.high; ++k) up_to_high += pmf(k, n, p);
      EXPECT_LE(below_low, 0.025 + 1e-12) << n << " " << p;
      EXPECT_GT(below_low + pmf(r.low, n, p), 0.025) << n << " " << p;
      EXPECT_GE(up_to_high, 0.975 - 1e-12) << n << " " << p;
      if (r.high > 0) EXPECT_LT(up_to_high - pmf(r.high, n, p), 0.975) << n << " " << p;
    }
}

TEST(Fit, ACellMissingAtOnePointIsLeftOutOfEveryPointsLikelihood) {
  const std::vector<ct::ObservedCell> real{real_cell("tape", "flat", 5, 0),
                                           real_cell("tape", "crumpled", 9, 3)};
  std::vector<std::vector<ct::CellSummary>> grid{
      {sim_cell("tape", "flat", 4, 0), sim_cell("tape", "crumpled", 4, 1)},
      {sim_cell("tape", "flat", 4, 1)}};
  const auto fit = ct::fit_grid(grid, real);
  EXPECT_EQ(fit.cells, std::vector<std::string>{"classical/tape/flat"});
  EXPECT_EQ(fit.unfitted, std::vector<std::string>{"classical/tape/crumpled"});
  EXPECT_EQ(fit.points[0].terms.size(), 1u);
  EXPECT_TRUE(fit.hold_out.empty());  // one cell: nothing to hold out
  EXPECT_THROW(ct::fit_grid({}, real), clearbag::InputError);
  EXPECT_THROW(ct::fit_grid({{sim_cell("rubber", "flat", 3, 3)}}, real), clearbag::InputError);
}

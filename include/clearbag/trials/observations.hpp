#pragma once
/// The real robot's grasp trials as binomial data, and how well a simulated parameter set explains
/// them. The paper's trial counts (results/paper_observations.json) are the only real data on grasp
/// physics; a model's cell rates are judged against them by an exact test over every cell at once.
///
///   simulated rate of cell c:  p_c = (k_c + 1/2) / (n_c + 1)    (Jeffreys: never exactly 0 or 1)
///   joint likelihood:          L(x) = prod_c Binom(x_c; N_c, p_c)
///   exact p-value:             P_p( L(X) <= L(x_observed) )    over every outcome X of the cells
///
/// A parameter set whose p-value is below alpha (0.05) is rejected: the real counts would be
/// improbable under it. The region of parameter sets not rejected is the model's uncertainty.

#include <optional>
#include <string>
#include <vector>

#include "clearbag/trials/stats.hpp"

namespace clearbag::trials {

/// One cell of real trials (planner x tips x bag), as the paper reports it.
struct ObservedCell {
  std::string planner, tips, bag;
  int trials = 0;
  int successes = 0;
  std::optional<int> good_choices;     ///< the authors' subjective "good grasp target" count
  std::optional<int> slipped_lifting;  ///< failures where the bag slipped out on the way up
  std::string source;                  ///< the paper's sentence the counts come from
};

/// Reads the observations file. Throws InputError naming the file and the field for a missing or
/// inconsistent count (successes > trials, slipped_lifting > failures, ...).
std::vector<ObservedCell> load_observations(const std::string& path);

/// log of the binomial probability mass Binom(k; n, p); -inf where it is 0. n >= 0, 0 <= k <= n.
double binomial_log_pmf(int k, int n, double p);

/// Jeffreys point estimate (k + 1/2) / (n + 1) of a simulated rate from k of n trials.
double jeffreys_rate(int k, int n);

/// One binomial count to be explained: `observed` of `trials` at the model's probability `p`.
struct BinomialTerm {
  int observed = 0;
  int trials = 0;
  double p = 0.5;
};

/// The exact joint p-value defined above: the model's probability of outcomes at most as likely
/// as the observed ones. Outcomes are enumerated (the paper's cells have 5 to 11 trials, so the
/// product of (n_c + 1) is small); throws InputError when that product exceeds 10^7.
double exact_joint_p_value(const std::vector<BinomialTerm>& terms);

/// Fisher's exact test, two-sided, for the 2x2 table [[a, b], [c, d]] (successes, failures of two
/// groups): the probability, at fixed margins, of tables no more likely than the observed one.
double fisher_exact_two_sided(int a, int b, int c, int d);

/// How one real cell compares with the simulated cell of the same planner, tips and bag.
struct CellJudgement {
  ObservedCell real;
  int sim_trials = 0, sim_successes = 0;  ///< valid simulated trials (unstable ones apart)
  double p_sim = 0.0;                     ///< jeffreys_rate of the simulated cell
  double p_value = 1.0;                   ///< exact_joint_p_value of this cell alone
  /// The share of failures that slipped while lifting, where the paper counts it: simulated
  /// slips of simulated failures (Jeffreys) and that term's p-value against the real count.
  std::optional<double> slip_share_sim;
  std::optional<double> slip_p_value;
};

/// Every real cell that has a simulated counterpart, and the joint exact p-value of all their
/// success counts and slip counts together.
struct Judgement {
  std::vector<CellJudgement> cells;
  std::vector<ObservedCell> unmatched;  ///< real cells the simulation has no trials for
  double joint_p_value = 1.0;
  bool rejected(double alpha = 0.05) const { return joint_p_value < alpha; }
};

/// Judges simulated cells (summarize() of a sweep's records) against the real observations.
Judgement judge(const std::vector<CellSummary>& sim, const std::vector<ObservedCell>& real);

nlohmann::json to_json(const Judgement& j);

}  // namespace clearbag::trials

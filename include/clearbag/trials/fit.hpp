#pragma once
/// Fitting the simulation's parameters to the paper's real trial counts over a grid of parameter
/// sets. Each grid point is a set of simulated cells (summarize() of its sweep); each is scored by
/// how well its rates explain every real count at once (observations.hpp):
///
///   terms of a point:    every real cell's successes of its trials, and where the paper counts
///                        them, its slips while lifting of its failures (binomial each, at the
///                        point's Jeffreys rate of the same cell)
///   log-likelihood:      sum over terms of log Binom(observed; trials, p_sim)
///   consistent at alpha: exact_joint_p_value(terms) >= alpha
///   best point:          the largest log-likelihood (the first of equals, in grid order)
///
/// Leave one cell out: the best point found without a cell's terms predicts that cell; the
/// prediction is its Jeffreys rate, the rate's Wilson interval, the central 95 % range of counts
/// out of the real trials under it, and the exact p-value of the real count.
///
/// The simulated rates are taken as known (their own sampling error is not propagated): with few
/// simulated trials per cell a point's verdict is only as firm as its Wilson intervals.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clearbag/trials/observations.hpp"
#include "clearbag/trials/stats.hpp"

namespace clearbag::trials {

/// "planner/tips/bag": names a cell in fits, tables and hold-outs.
std::string cell_key(const std::string& planner, const std::string& tips, const std::string& bag);

/// One binomial term of a fit and what it counts.
struct FitTerm {
  std::string cell;   ///< cell_key of the real cell
  std::string count;  ///< "successes" (of the trials) or "slipped_lifting" (of the failures)
  BinomialTerm term;
};

/// The terms with which `sim` explains the real cells named in `cells` (cell_key); a named cell
/// without simulated trials throws InputError naming it. A slip term needs at least one real
/// failure; the simulated share is Jeffreys' of the simulated failures (1/2 when there are none).
std::vector<FitTerm> fit_terms(const std::vector<CellSummary>& sim,
                               const std::vector<ObservedCell>& real,
                               const std::vector<std::string>& cells);

/// Sum of binomial_log_pmf over the terms.
double joint_log_likelihood(const std::vector<FitTerm>& terms);

/// Central range [low, high] of Binom(n, p) holding at least 95 %: low is the smallest count whose
/// lower tail P(X <= low) exceeds 2.5 %, high the smallest whose lower tail reaches 97.5 %.
struct CountRange {
  int low = 0, high = 0;
};
CountRange binomial_central_range(int n, double p, double level = 0.95);

/// One grid point's verdict.
struct PointFit {
  double log_likelihood = 0.0;
  double p_value = 1.0;
  bool consistent = true;
  std::vector<FitTerm> terms;
};

/// One cell left out of the fit and predicted by the best point of the others.
struct HoldOut {
  ObservedCell real;
  std::size_t best_point = 0;  ///< index into the grid, fitted on the other cells
  int sim_trials = 0, sim_successes = 0;
  double p_predicted = 0.5;  ///< jeffreys_rate of the best point's cell
  Interval sim_ci;           ///< Wilson 95 % of the best point's cell
  CountRange range;          ///< central 95 % of counts out of real.trials at p_predicted
  double p_value = 1.0;      ///< exact p-value of the real count at p_predicted
  bool inside = true;        ///< the real count lies in `range`
};

/// The fit over the whole grid.
struct GridFit {
  std::vector<std::string> cells;     ///< the real cells fitted: those every point has trials for
  std::vector<std::string> unfitted;  ///< real cells some point has no trials for
  std::vector<PointFit> points;       ///< one per grid point, in grid order
  std::size_t best = 0;
  std::vector<std::size_t> consistent;  ///< indices of the points not rejected at alpha
  std::vector<HoldOut> hold_out;        ///< one per fitted cell (when at least two are fitted)
  double alpha = 0.05;
};

/// Fits the grid: `sim[i]` is grid point i's cells. Throws InputError for an empty grid or when
/// no real cell has simulated trials at every point.
GridFit fit_grid(const std::vector<std::vector<CellSummary>>& sim,
                 const std::vector<ObservedCell>& real, double alpha = 0.05);

nlohmann::json to_json(const GridFit& fit);

}  // namespace clearbag::trials

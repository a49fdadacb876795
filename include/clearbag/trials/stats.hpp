#pragma once
/// Success rates with honest intervals.

#include <map>
#include <string>
#include <vector>

#include "clearbag/trials/outcome.hpp"

namespace clearbag::trials {

/// A confidence interval of a rate, [low, high] in [0, 1].
struct Interval {
  double low = 0.0, high = 1.0;
};

/// Wilson score interval for `successes` out of `trials` at normal quantile z (1.96: 95 %).
/// Defined for trials = 0 as [0, 1].
Interval wilson_interval(int successes, int trials, double z = 1.959963984540054);

/// One cell of the results matrix. Unstable trials are counted apart and excluded from `trials`,
/// so that a diverging simulation never counts silently as a failed grasp.
struct CellSummary {
  std::string planner, tips, bag;
  int trials = 0;  ///< valid (not unstable) trials
  int successes = 0;
  int unstable = 0;
  double rate = 0.0;                         ///< successes / trials (0 when trials = 0)
  Interval ci;                               ///< Wilson 95 %
  std::map<std::string, int> failure_modes;  ///< by to_string(FailureMode), successes excluded
};

/// Groups outcomes by (planner, tips, bag), in first-seen order of planners, tips and bags.
std::vector<CellSummary> summarize(const std::vector<TrialOutcome>& outcomes);

nlohmann::json to_json(const CellSummary& c);

}  // namespace clearbag::trials

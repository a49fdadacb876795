#include "clearbag/trials/stats.hpp"

#include <algorithm>
#include <cmath>

namespace clearbag::trials {

Interval wilson_interval(int successes, int trials, double z) {
  if (trials <= 0) return {0.0, 1.0};
  const double n = trials, p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<CellSummary> summarize(const std::vector<TrialOutcome>& outcomes) {
  std::vector<CellSummary> cells;
  auto find_cell = [&](const TrialSpec& s) -> CellSummary& {
    for (auto& c : cells)
      if (c.planner == s.planner && c.tips == to_string(s.tips) && c.bag == to_string(s.bag))
        return c;
    CellSummary c;
    c.planner = s.planner;
    c.tips = to_string(s.tips);
    c.bag = to_string(s.bag);
    cells.push_back(c);
    return cells.back();
  };
  for (const auto& o : outcomes) {
    CellSummary& c = find_cell(o.spec);
    if (o.failure == FailureMode::kUnstable) {
      ++c.unstable;
      continue;
    }
    ++c.trials;
    if (o.success)
      ++c.successes;
    else
      ++c.failure_modes[to_string(o.failure)];
  }
  for (auto& c : cells) {
    c.rate = c.trials ? static_cast<double>(c.successes) / c.trials : 0.0;
    c.ci = wilson_interval(c.successes, c.trials);
  }
  return cells;
}

nlohmann::json to_json(const CellSummary& c) {
  return {{"planner", c.planner},
          {"tips", c.tips},
          {"bag", c.bag},
          {"trials", c.trials},
          {"successes", c.successes},
          {"unstable", c.unstable},
          {"rate", c.rate},
          {"ci_low", c.ci.low},
          {"ci_high", c.ci.high},
          {"failure_modes", c.failure_modes}};
}

}  // namespace clearbag::trials

#pragma once
/// The reports of `clearbag lab fit`: fit.json and fit.md of a fitted grid.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clearbag/trials/fit.hpp"
#include "clearbag/trials/outcome.hpp"
#include "sim/fit_grid.hpp"

namespace clearbag::cli {

/// One grid point's trials as read from its sweep folder(s).
struct FitPointTrials {
  FitPointSpec spec;
  std::vector<trials::TrialOutcome> outcomes;
  std::vector<trials::CellSummary> cells;  ///< summarize(outcomes)
};

/// Where the grasps landed (TrialOutcome::landed_on) per cell, and whether every grid point's
/// trial of the same key landed on the same kind of spot: in pinch trials the planner decides on
/// the settled bag's frames, before the capture parameters act, so the choices should not change.
struct Landings {
  /// cell_key -> landed_on -> count, over the first grid point's trials.
  std::map<std::string, std::map<std::string, int>> by_cell;
  bool same_at_every_point = true;
};
Landings landings(const std::vector<FitPointTrials>& points);

nlohmann::json fit_report_json(const std::vector<FitAxis>& axes,
                               const std::vector<FitPointTrials>& points,
                               const trials::GridFit& fit, const std::string& observations_path);

std::string fit_report_markdown(const std::vector<FitAxis>& axes,
                                const std::vector<FitPointTrials>& points,
                                const trials::GridFit& fit,
                                const std::vector<trials::ObservedCell>& real,
                                const std::string& observations_path);

}  // namespace clearbag::cli

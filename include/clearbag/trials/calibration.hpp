#pragma once
/// The calibration of the grasp physics against the real robot's observations: scripted pinches
/// at chosen spots (flat, crease, edge, over the ball) x tips x seeds, and the success table.

#include <functional>
#include <string>
#include <vector>

#include "clearbag/trials/pinch.hpp"

namespace clearbag::sim {

/// One cell of the calibration table: a spot and a tip material over the seeds, with its counts.
struct CalibrationCell {
  PinchSpot spot = PinchSpot::kFlat;
  TipMaterial tips = TipMaterial::kRubber;
  int trials = 0, successes = 0, unstable = 0, no_spot = 0;
  int slipped_closing = 0, slipped_lifting = 0, ball_only = 0;
  int successes_through_ball = 0;  ///< successes with the ball between the pads at the end
  double median_ridge_mm = 0;      ///< highest film between the faces at the catch, median [mm]
};

struct CalibrationOptions {
  int seeds = 20;  ///< pinches per cell
  std::uint64_t first_seed = 0;
  std::vector<PinchSpot> spots{PinchSpot::kFlat, PinchSpot::kCrease, PinchSpot::kEdge,
                               PinchSpot::kBall};
  std::vector<TipMaterial> tips{TipMaterial::kRubber, TipMaterial::kTape};
  std::string cache_dir;  ///< settled bag states (empty: none)
  SimConfig base;         ///< everything but bag, tips and seed
  PinchScript script;     ///< the pinch's timing (lift: the trials' executor's)
};

/// Runs the table. Bags: crumpled for the crease spot, flat for the others. Seeds are the outer
/// loop: `progress` is called after each pinch with (done, total, the result), `round_done` after
/// each seed with (seeds done, the table so far), so a long run can save partial tables.
std::vector<CalibrationCell> run_calibration(
    const CalibrationOptions& opt,
    const std::function<void(int, int, const PinchResult&)>& progress = {},
    const std::function<void(int, const std::vector<CalibrationCell>&)>& round_done = {});

}  // namespace clearbag::sim

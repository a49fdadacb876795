#include "clearbag/sim/calibration.hpp"

#include <algorithm>

namespace clearbag::sim {

std::vector<CalibrationCell> run_calibration(
    const CalibrationOptions& opt, const std::function<void(int, int, const PinchResult&)>& progress) {
  std::vector<CalibrationCell> cells;
  const int total = static_cast<int>(opt.spots.size() * opt.tips.size()) * opt.seeds;
  int done = 0;
  for (PinchSpot spot : opt.spots) {
    for (TipMaterial tips : opt.tips) {
      CalibrationCell cell;
      cell.spot = spot;
      cell.tips = tips;
      std::vector<double> ridges;
      for (int s = 0; s < opt.seeds; ++s) {
        SimConfig cfg = opt.base;
        cfg.bag = spot == PinchSpot::kCrease ? BagState::kCrumpled : BagState::kFlat;
        cfg.tips = tips;
        cfg.seed = opt.first_seed + static_cast<std::uint64_t>(s);
        World world(cfg);
        PinchResult r;
        if (!world.prepare(opt.cache_dir)) {
          r.outcome = GraspOutcome::kUnstable;
          r.unstable_reason = world.status().reason;
        } else {
          std::mt19937_64 rng(cfg.seed * 7919 + static_cast<int>(spot));
          const auto g = choose_spot(world, spot, rng);
          if (!g) {
            ++cell.no_spot;
            ++done;
            if (progress) progress(done, total, r);
            continue;
          }
          r = run_scripted_pinch(world, *g);
        }
        ++cell.trials;
        switch (r.outcome) {
          case GraspOutcome::kSuccess: ++cell.successes; break;
          case GraspOutcome::kUnstable: ++cell.unstable; break;
          case GraspOutcome::kSlippedClosing: ++cell.slipped_closing; break;
          case GraspOutcome::kSlippedLifting: ++cell.slipped_lifting; break;
          case GraspOutcome::kBallOnly: ++cell.ball_only; break;
        }
        ridges.push_back(1000 * r.ridge_height_m);
        ++done;
        if (progress) progress(done, total, r);
      }
      if (!ridges.empty()) {
        std::nth_element(ridges.begin(), ridges.begin() + ridges.size() / 2, ridges.end());
        cell.median_ridge_mm = ridges[ridges.size() / 2];
      }
      cells.push_back(cell);
    }
  }
  return cells;
}

}  // namespace clearbag::sim

#include "clearbag/trials/calibration.hpp"

#include <algorithm>

namespace clearbag::sim {

std::vector<CalibrationCell> run_calibration(
    const CalibrationOptions& opt,
    const std::function<void(int, int, const PinchResult&)>& progress,
    const std::function<void(int, const std::vector<CalibrationCell>&)>& round_done) {
  // Seeds outermost: after each seed every cell has the same seeds, so a run stopped early (or
  // its partial table, see round_done) is still a fair comparison between cells.
  std::vector<CalibrationCell> cells;
  for (PinchSpot spot : opt.spots)
    for (TipMaterial tips : opt.tips) {
      CalibrationCell cell;
      cell.spot = spot;
      cell.tips = tips;
      cells.push_back(cell);
    }
  std::vector<std::vector<double>> ridges(cells.size());
  const int total = static_cast<int>(cells.size()) * opt.seeds;
  int done = 0;
  for (int s = 0; s < opt.seeds; ++s) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      CalibrationCell& cell = cells[c];
      SimConfig cfg = opt.base;
      cfg.bag = cell.spot == PinchSpot::kCrease ? BagState::kCrumpled : BagState::kFlat;
      cfg.tips = cell.tips;
      cfg.seed = opt.first_seed + static_cast<std::uint64_t>(s);
      World world(cfg);
      PinchResult r;
      ++done;
      if (!world.prepare(opt.cache_dir)) {
        r.outcome = GraspOutcome::kUnstable;
        r.unstable_reason = world.status().reason;
      } else {
        std::mt19937_64 rng(cfg.seed * 7919 + static_cast<int>(cell.spot));
        const auto g = choose_spot(world, cell.spot, rng);
        if (!g) {
          ++cell.no_spot;
          if (progress) progress(done, total, r);
          continue;
        }
        r = run_scripted_pinch(world, *g, opt.script);
      }
      ++cell.trials;
      switch (r.outcome) {
        case GraspOutcome::kSuccess:
          ++cell.successes;
          if (r.ball_held) ++cell.successes_through_ball;
          break;
        case GraspOutcome::kUnstable:
          ++cell.unstable;
          break;
        case GraspOutcome::kSlippedClosing:
          ++cell.slipped_closing;
          break;
        case GraspOutcome::kSlippedLifting:
          ++cell.slipped_lifting;
          break;
        case GraspOutcome::kBallOnly:
          ++cell.ball_only;
          break;
      }
      ridges[c].push_back(1000 * r.ridge_height_m);
      std::vector<double> sorted = ridges[c];
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      cell.median_ridge_mm = sorted[sorted.size() / 2];
      if (progress) progress(done, total, r);
    }
    if (round_done) round_done(s + 1, cells);
  }
  return cells;
}

}  // namespace clearbag::sim

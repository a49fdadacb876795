// Tests of the grasp calibration against what was seen on the real robot: the calibration table
// of the code reproduces the real observations (long), and the mechanism behind the flat-film row
// (a rubber sole drags a fold, tape slides) on one bag state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "clearbag/trials/calibration.hpp"
#include "clearbag/trials/pinch.hpp"
#include "clearbag/trials/stats.hpp"

namespace clearbag::sim {
namespace {

struct Row {
  int trials = 0, successes = 0, unstable = 0, ball_only = 0, through_ball = 0;
};

// The calibration table of the code as it is: `clearbag sim calibrate --seeds N` (run_calibration)
// on the default world, N from CLEARBAG_CALIBRATION_SEEDS (default 5), settled states cached in
// CLEARBAG_CALIBRATION_CACHE (default: a folder under the temporary directory).
std::map<std::string, Row> calibration_table() {
  CalibrationOptions opt;
  const char* seeds = std::getenv("CLEARBAG_CALIBRATION_SEEDS");
  opt.seeds = seeds ? std::max(1, std::atoi(seeds)) : 5;
  const char* cache = std::getenv("CLEARBAG_CALIBRATION_CACHE");
  opt.cache_dir =
      cache ? std::string(cache)
            : (std::filesystem::temp_directory_path() / "clearbag_calibration_cache").string();
  std::map<std::string, Row> rows;
  for (const auto& c : run_calibration(opt)) {
    Row r;
    r.trials = c.trials;
    r.successes = c.successes;
    r.unstable = c.unstable;
    r.ball_only = c.ball_only;
    r.through_ball = c.successes_through_ball;
    rows[to_string(c.spot) + "/" + to_string(c.tips)] = r;
  }
  return rows;
}

// "Mostly": more than half of the pinches.
bool mostly(int k, int n) { return n > 0 && 2 * k > n; }

// Long (about 40 pinches, 10 min on one core): runs only with CLEARBAG_SIM_LONG=1 (`ctest -C long
// -L sim_long`; tests/CMakeLists.txt).
TEST(SimCalibration, CalibrationTableReproducesTheRealObservations) {
  if (!std::getenv("CLEARBAG_SIM_LONG"))
    GTEST_SKIP() << "long test: CLEARBAG_SIM_LONG=1 (ctest -C long -L sim_long)";
  const auto t = calibration_table();
  int pinches = 0, unstable = 0;
  for (const char* cell : {"flat/rubber", "flat/tape", "crease/rubber", "crease/tape",
                           "edge/rubber", "edge/tape", "ball/rubber", "ball/tape"}) {
    ASSERT_TRUE(t.count(cell)) << cell;
    // 5, not the seeds' 20: a crumpled state without a raised crease has no crease spot (no_spot),
    // so crease cells pinch fewer bags.
    EXPECT_GE(t.at(cell).trials, 5) << cell << ": too few pinches to judge";
    pinches += t.at(cell).trials;
    unstable += t.at(cell).unstable;
  }
  // Unstable pinches are counted apart, never as outcomes; the table must not show a rate above
  // the trials' 1 % bound: the Wilson 95 % interval of the unstable share starts below it.
  EXPECT_LT(trials::wilson_interval(unstable, pinches).low, 0.01)
      << unstable << " unstable in " << pinches;
  // Bullet 1: on flat film tape mostly slips off, rubber mostly holds.
  EXPECT_FALSE(mostly(t.at("flat/tape").successes, t.at("flat/tape").trials));
  EXPECT_TRUE(mostly(t.at("flat/rubber").successes, t.at("flat/rubber").trials));
  // Bullet 2: across a raised crease and on the sealed edge rubber mostly holds (the paper's
  // classical planner with rubber held 5 of 5 on either bag). Tape across a crease sometimes
  // holds: with tape the same planner held 3 of 9 crumpled bags, with good choices similar to
  // rubber's, so good tape grasps did not mostly hold and "mostly" is no real observation
  // (docs/design/trial_fit.md). On flat bags the paper's good tape choices, such as the edge,
  // held none of 5 trials: tape on the seal does not mostly hold (docs/design/seal_share.md).
  for (const char* cell : {"crease/rubber", "edge/rubber"})
    EXPECT_TRUE(mostly(t.at(cell).successes, t.at(cell).trials)) << cell;
  EXPECT_GT(t.at("crease/tape").successes, 0);
  EXPECT_FALSE(mostly(t.at("edge/tape").successes, t.at("edge/tape").trials));
  // Over the ball the pads close on the ball through the film. A bag lifted that way is a success
  // (the paper's task: the bag with the ball in it), counted apart as successes_through_ball; the
  // ball up with the bag left down is ball_only. With both tips some bag must be lifted that way:
  // the mechanism the rule is about is in the table.
  for (const char* cell : {"ball/rubber", "ball/tape"})
    EXPECT_GT(t.at(cell).through_ball, 0) << cell;
}

TEST(SimCalibration, RubberDragsAFoldAndHoldsWhereTapeSlipsOnTheSameFlatBag) {
  // Seed 1 of the table's flat row (recipe 3 placement): the same bag state and grasp for both
  // tips, on film that lies flat (seed 0's spot there stands on a 6 mm ridge that tape catches
  // too).
  CalibrationOptions opt;
  opt.seeds = 1;
  opt.spots = {PinchSpot::kFlat};
  const double h_min = opt.base.capture.h_min_m;
  std::map<TipMaterial, PinchResult> res;
  for (TipMaterial tips : {TipMaterial::kRubber, TipMaterial::kTape}) {
    SimConfig c = opt.base;
    c.bag = BagState::kFlat;
    c.tips = tips;
    c.seed = 1;
    World w(c);
    ASSERT_TRUE(w.prepare()) << w.status().reason;
    std::mt19937_64 rng(c.seed * 7919 + static_cast<int>(PinchSpot::kFlat));
    const auto g = choose_spot(w, PinchSpot::kFlat, rng);
    ASSERT_TRUE(g);
    res[tips] = run_scripted_pinch(w, *g);
    EXPECT_NE(res[tips].outcome, GraspOutcome::kUnstable) << res[tips].unstable_reason;
  }
  const auto& rubber = res[TipMaterial::kRubber];
  const auto& tape = res[TipMaterial::kTape];
  // No particle stands h_min high between the faces of either: lying film.
  EXPECT_LT(rubber.ridge_height_m, h_min);
  EXPECT_LT(tape.ridge_height_m, h_min);
  // Rubber drags the pressed film from both sides into a fold (about the 18 mm stroke each side
  // travels, halved); tape (mu 0.35 below the film's 0.5) slides and drags none.
  EXPECT_GT(rubber.fold_height_m, h_min);
  EXPECT_EQ(tape.fold_height_m, 0.0);
  EXPECT_EQ(rubber.outcome, GraspOutcome::kSuccess) << to_string(rubber.outcome);
  EXPECT_GT(rubber.lifted_fraction, 0.5);
  EXPECT_EQ(tape.outcome, GraspOutcome::kSlippedClosing) << to_string(tape.outcome);
}

}  // namespace
}  // namespace clearbag::sim

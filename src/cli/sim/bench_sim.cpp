// clearbag bench rows of the sim module: physics speed during contact, frame render time, settle time, World construction.
#include <chrono>

#include "bench_registry.hpp"
#include "clearbag/trials/pinch.hpp"
#include "clearbag/sim/renderer.hpp"

namespace clearbag::cli {
namespace {

std::vector<BenchRow> sim_rows(const BenchOptions& opt) {
  std::vector<BenchRow> rows;
  sim::SimConfig cfg;
  cfg.bag = sim::BagState::kCrumpled;
  cfg.tips = sim::TipMaterial::kRubber;
  cfg.seed = 0;
  {
    sim::World w(cfg);
    w.prepare();
    rows.push_back({"sim: settle a crumpled bag (wall)", "sim_settle_crumpled_s", w.last_prepare_wall_s(), "s", "<= 5 s"});
    std::mt19937_64 rng(1);
    const auto g = sim::choose_spot(w, sim::PinchSpot::kCrease, rng);
    if (g) {
      const auto r = sim::run_scripted_pinch(w, *g);
      rows.push_back({"sim: real-time factor, scripted pinch (contact)", "sim_pinch_real_time_factor",
                      r.sim_s / r.wall_s, "x", ">= 0.5x"});
    }
  }
  {
    sim::World w(cfg);
    w.prepare();
    sim::Renderer renderer(w);
    std::uint64_t s = 0;
    const int reps = opt.repetitions > 0 ? opt.repetitions : 3;
    const double t = median_seconds(reps, [&] { renderer.render(s++); });
    rows.push_back({"sim: render 1280x720 RGB-D frame with film", "sim_render_ms", 1000 * t, "ms", "<= 100 ms"});
  }
  {
    // Every trial builds a World; its mjData (~250 MB for njmax 4000) comes from the pool of
    // spares (the Worlds above gave theirs back), not from mj_makeData (~1.5 s).
    const int reps = opt.repetitions > 0 ? opt.repetitions : 3;
    const double t = median_seconds(reps, [&] { sim::World w(cfg); });
    rows.push_back({"sim: build a World (model copy, data from the pool)", "sim_world_ms", 1000 * t, "ms", ""});
  }
  return rows;
}

const bool registered = register_bench("sim", sim_rows);

}  // namespace
}  // namespace clearbag::cli

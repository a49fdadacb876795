// Benchmark rows of the sim module: settle time, physics speed during contact, frame render time,
// World construction.
#include <memory>
#include <random>

#include "bench_rows.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/trials/pinch.hpp"

namespace clearbag::bench {
namespace {

sim::SimConfig crumpled_rubber() {
  sim::SimConfig cfg;
  cfg.bag = sim::BagState::kCrumpled;
  cfg.tips = sim::TipMaterial::kRubber;
  cfg.seed = 0;
  return cfg;
}

// One rendered 1280x720 RGB-D frame (film included) of a settled crumpled bag.
std::function<void()> render() {
  struct State {
    sim::World world{crumpled_rubber()};
    std::unique_ptr<sim::Renderer> renderer;
    std::uint64_t seed = 0;
  };
  auto s = std::make_shared<State>();
  s->world.prepare();
  s->renderer = std::make_unique<sim::Renderer>(s->world);
  return [s] { s->renderer->render(s->seed++); };
}

// One World built: every trial builds one; its mjData (~250 MB for njmax 4000) comes from the pool
// of spares (a World destroyed gives its data back), not from mj_makeData (~1.5 s).
std::function<void()> build_world() {
  return [] { sim::World w(crumpled_rubber()); };
}

}  // namespace

std::vector<Workload> sim_workloads() {
  return {{"sim_render", 1, render}, {"sim_world", 1, build_world}};
}

std::vector<BenchRow> sim_rows(const BenchOptions& opt) {
  std::vector<BenchRow> rows;
  {
    sim::World w(crumpled_rubber());
    w.prepare();
    rows.push_back({"sim: settle a crumpled bag (wall)", "sim_settle_crumpled_s",
                    w.last_prepare_wall_s(), "s", "<= 5 s"});
    std::mt19937_64 rng(1);
    const auto g = sim::choose_spot(w, sim::PinchSpot::kCrease, rng);
    if (g) {
      const auto r = sim::run_scripted_pinch(w, *g);
      rows.push_back({"sim: real-time factor, scripted pinch (contact)",
                      "sim_pinch_real_time_factor", r.sim_s / r.wall_s, "x", ">= 0.5x"});
    }
  }
  const int reps = opt.repetitions > 0 ? opt.repetitions : 3;
  const auto w = sim_workloads();
  rows.push_back({"sim: render 1280x720 RGB-D frame with film", "sim_render_ms",
                  1000 * seconds_per_op(w[0], reps), "ms", "<= 100 ms"});
  rows.push_back({"sim: build a World (model copy, data from the pool)", "sim_world_ms",
                  1000 * seconds_per_op(w[1], reps), "ms", ""});
  return rows;
}

}  // namespace clearbag::bench

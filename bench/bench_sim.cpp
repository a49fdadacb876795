// Google Benchmark programs of the sim module.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "register_workloads.hpp"

namespace {

clearbag::sim::World& crumpled_world() {
  static clearbag::sim::World w([] {
    clearbag::sim::SimConfig c;
    c.bag = clearbag::sim::BagState::kCrumpled;
    return c;
  }());
  static bool prepared = w.prepare();
  (void)prepared;
  return w;
}

void BM_Sim_StepBagAtRest(benchmark::State& state) {
  auto& w = crumpled_world();
  const auto s0 = w.save_state();
  for (auto _ : state) benchmark::DoNotOptimize(w.step(10));
  w.restore_state(s0);
  state.counters["sim_s_per_s"] =
      benchmark::Counter(0.01 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sim_StepBagAtRest)->Unit(benchmark::kMillisecond);

double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void BM_Sim_RenderFrame(benchmark::State& state) {
  auto& w = crumpled_world();
  clearbag::sim::Renderer r(w);
  std::uint64_t s = 0;
  r.render(s++);  // the first frame also builds the crinkle map and the noise field
  const double cpu0 = process_cpu_s();
  for (auto _ : state) benchmark::DoNotOptimize(r.render(s++));
  // CPU of all threads (llvmpipe's and OpenCV's included; the "CPU" column is this thread's only).
  state.counters["process_cpu_ms"] =
      1000 * (process_cpu_s() - cpu0) / std::max<std::int64_t>(1, state.iterations());
}
BENCHMARK(BM_Sim_RenderFrame)->Unit(benchmark::kMillisecond);

void BM_Sim_PrepareCrumpled(benchmark::State& state) {
  for (auto _ : state) {
    clearbag::sim::SimConfig c;
    c.bag = clearbag::sim::BagState::kCrumpled;
    clearbag::sim::World w(c);
    benchmark::DoNotOptimize(w.prepare());
  }
}
BENCHMARK(BM_Sim_PrepareCrumpled)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

// The workloads of `clearbag bench`'s sim rows, as BM_<key> (bench/rows/sim_rows.cpp).
namespace {
const bool registered_workloads =
    clearbag::bench::register_workloads(clearbag::bench::sim_workloads());
}  // namespace

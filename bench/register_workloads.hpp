#pragma once
/// Registers the workloads `clearbag bench` measures as Google Benchmark benchmarks BM_<key>, so
/// that each program in bench/ runs the same operations as the command (bench/rows/bench_rows.hpp).

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "bench_rows.hpp"

namespace clearbag::bench {

/// For a static initialiser in a benchmark program: `const bool r = register_workloads(...)`.
/// The workload's state is built when its benchmark first runs, not at registration.
inline bool register_workloads(std::vector<Workload> workloads) {
  for (auto& w : workloads) {
    auto shared = std::make_shared<Workload>(std::move(w));
    benchmark::RegisterBenchmark(("BM_" + shared->key).c_str(), [shared](benchmark::State& state) {
      const std::function<void()> call = shared->setup();
      for (auto _ : state) call();
      state.SetItemsProcessed(state.iterations() * shared->ops);
    })->Unit(benchmark::kMicrosecond);
  }
  return true;
}

}  // namespace clearbag::bench

#pragma once
/// Figures for `clearbag bench`: each module registers a function that measures its rows.

#include <functional>
#include <string>
#include <vector>

namespace clearbag::cli {

struct BenchOptions {
  std::string frames_path;  ///< --frames: an (N, H, W, 3) uint8 npy or a folder of PNGs; empty = synthetic
  int repetitions = 0;      ///< 0 = each row's own default
};

struct BenchRow {
  std::string name;     ///< what was measured, for the table
  std::string key;      ///< JSON key (e.g. "classical_ms")
  double value = 0.0;   ///< the median
  std::string unit;     ///< "ms", "us"
  std::string target;   ///< e.g. "<= 5 ms", empty when none
};

using BenchFunction = std::function<std::vector<BenchRow>(const BenchOptions&)>;

/// Registers a group of rows (call from a static initialiser in a bench_<module>.cpp).
bool register_bench(const std::string& group, BenchFunction fn);
/// Registered groups in registration order.
std::vector<std::pair<std::string, BenchFunction>>& bench_groups();

/// Median of the wall times [s] of `repeats` calls of fn, after one warm-up call.
double median_seconds(int repeats, const std::function<void()>& fn);

}  // namespace clearbag::cli

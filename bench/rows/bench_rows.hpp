#pragma once
/// The benchmark suite's measured operations, shared by `clearbag bench` (a table of medians) and
/// the Google Benchmark programs in bench/ (BM_<key>): each module's rows are measured by the same
/// code in both.

#include <functional>
#include <string>
#include <vector>

namespace clearbag::bench {

/// What the caller of a module's rows asks for (`clearbag bench` flags).
struct BenchOptions {
  std::string
      frames_path;  ///< --frames: an (N, H, W, 3) uint8 npy or a folder of PNGs; empty = synthetic
  int repetitions = 0;  ///< 0 = each row's own default
};

/// One figure of `clearbag bench`.
struct BenchRow {
  std::string name;    ///< what was measured, for the table
  std::string key;     ///< JSON key (e.g. "classical_ms")
  double value = 0.0;  ///< the median
  std::string unit;    ///< "ms", "us"
  std::string target;  ///< e.g. "<= 5 ms", empty when none
};

/// One measured operation: `setup()` builds its state (outside any timing) and returns the call to
/// time, which performs `ops` operations. `clearbag bench` reports the median wall time of a call
/// divided by `ops`; the Google Benchmark programs register it as BM_<key> (register_workloads in
/// bench/register_workloads.hpp).
struct Workload {
  std::string key;  ///< the row's JSON key, without its unit suffix (e.g. "control_step")
  int ops = 1;      ///< operations per call
  std::function<std::function<void()>()> setup;
};

/// Median of the wall times [s] of `repeats` calls of fn, after one warm-up call.
double median_seconds(int repeats, const std::function<void()>& fn);
/// The workload's median wall time per operation [s] over `repeats` calls.
double seconds_per_op(const Workload& w, int repeats);

/// The rows and workloads of each module, in the order `clearbag bench` prints them.
std::vector<Workload> control_workloads();
std::vector<BenchRow> control_rows(const BenchOptions& options);
/// frames_path as BenchOptions::frames_path; the planners run with one OpenCV thread.
std::vector<Workload> vision_workloads(const std::string& frames_path = "");
std::vector<BenchRow> vision_rows(const BenchOptions& options);
std::vector<Workload> learn_workloads();
std::vector<BenchRow> learn_rows(const BenchOptions& options);
std::vector<Workload> sim_workloads();
std::vector<BenchRow> sim_rows(const BenchOptions& options);
std::vector<Workload> trials_workloads();
std::vector<BenchRow> trials_rows(const BenchOptions& options);

}  // namespace clearbag::bench

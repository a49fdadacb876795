#include <algorithm>
#include <chrono>

#include "bench_rows.hpp"

namespace clearbag::bench {

double median_seconds(int repeats, const std::function<void()>& fn) {
  fn();  // warm-up: caches, lazy allocations
  std::vector<double> t;
  t.reserve(repeats);
  for (int i = 0; i < repeats; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

double seconds_per_op(const Workload& w, int repeats) {
  const std::function<void()> call = w.setup();
  return median_seconds(repeats, call) / w.ops;
}

}  // namespace clearbag::bench

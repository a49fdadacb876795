// clearbag bench: prints the figures a user cares about (medians, single thread) as a table or JSON.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

#include "bench_registry.hpp"
#include "commands.hpp"

namespace clearbag::cli {

std::vector<std::pair<std::string, BenchFunction>>& bench_groups() {
  static std::vector<std::pair<std::string, BenchFunction>> groups;
  return groups;
}

bool register_bench(const std::string& group, BenchFunction fn) {
  bench_groups().emplace_back(group, std::move(fn));
  return true;
}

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

namespace {
std::string machine_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      if (p != std::string::npos) return line.substr(p + 2);
    }
  }
  return "unknown CPU";
}
}  // namespace

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Measure planner, controller and de-noiser speed (medians, one thread)");
  auto opts = std::make_shared<BenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--frames", opts->frames_path,
                  "Frames for the planner timings: an (N, H, W, 3) uint8 .npy or a folder of PNGs");
  cmd->add_option("--repetitions", opts->repetitions, "Repetitions per figure (0 = defaults)");
  cmd->add_flag("--json", *json, "Print one JSON object instead of the table");
  cmd->callback([opts, json] {
    nlohmann::json out;
    out["machine"] = machine_name();
    out["hardware_threads"] = std::thread::hardware_concurrency();
    std::vector<BenchRow> rows;
    for (auto& [group, fn] : bench_groups()) {
      for (auto& r : fn(*opts)) rows.push_back(r);
    }
    for (const auto& r : rows) out[r.key] = r.value;
    if (*json) {
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::cout << "clearbag bench on " << out["machine"].get<std::string>() << " ("
              << out["hardware_threads"] << " hardware threads; medians, one thread)\n\n";
    std::cout << std::left << std::setw(52) << "figure" << std::right << std::setw(12) << "median"
              << "  " << std::left << std::setw(6) << "unit" << "target\n";
    std::cout << std::string(84, '-') << "\n";
    for (const auto& r : rows) {
      std::cout << std::left << std::setw(52) << r.name << std::right << std::setw(12)
                << std::fixed << std::setprecision(3) << r.value << "  " << std::left
                << std::setw(6) << r.unit << r.target << "\n";
    }
  });
}

}  // namespace clearbag::cli

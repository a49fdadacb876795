// clearbag bench: prints the figures a user cares about (medians, single thread) as a table or
// JSON. The rows are the benchmark suite's (bench/rows/), which the Google Benchmark programs run
// too.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench_rows.hpp"
#include "commands.hpp"

namespace clearbag::cli {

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
  auto* cmd = app.add_subcommand(
      "bench", "Measure planner, controller and de-noiser speed (medians, one thread)");
  auto opts = std::make_shared<bench::BenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--frames", opts->frames_path,
                  "Frames for the planner timings: an (N, H, W, 3) uint8 .npy or a folder of PNGs");
  cmd->add_option("--repetitions", opts->repetitions, "Repetitions per figure (0 = defaults)");
  cmd->add_flag("--json", *json, "Print one JSON object instead of the table");
  cmd->callback([opts, json] {
    nlohmann::json out;
    out["machine"] = machine_name();
    out["hardware_threads"] = std::thread::hardware_concurrency();
    std::vector<bench::BenchRow> rows;
    const auto add = [&](std::vector<bench::BenchRow> more) {
      for (auto& r : more) rows.push_back(std::move(r));
    };
    add(bench::control_rows(*opts));
    add(bench::vision_rows(*opts));
#ifdef CLEARBAG_HAVE_LEARN
    add(bench::learn_rows(*opts));
#endif
#ifdef CLEARBAG_HAVE_SIM
    add(bench::sim_rows(*opts));
    add(bench::trials_rows(*opts));
#endif
    for (const auto& r : rows) out[r.key] = r.value;
    if (*json) {
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::cout << "clearbag bench on " << out["machine"].get<std::string>() << " ("
              << out["hardware_threads"] << " hardware threads; medians, one thread)\n\n";
    std::cout << std::left << std::setw(52) << "figure" << std::right << std::setw(12) << "median"
              << "  " << std::left << std::setw(6) << "unit"
              << "target\n";
    std::cout << std::string(84, '-') << "\n";
    for (const auto& r : rows) {
      std::cout << std::left << std::setw(52) << r.name << std::right << std::setw(12) << std::fixed
                << std::setprecision(3) << r.value << "  " << std::left << std::setw(6) << r.unit
                << r.target << "\n";
    }
  });
}

}  // namespace clearbag::cli

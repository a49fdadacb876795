// clearbag demo: for now a scripted pinch on the highest crease of a crumpled bag (seed 0, tape
// tips) in the simulated world; the closed-loop trial with a planner (issue 5) replaces it.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "clearbag/sim/pinch.hpp"
#include "commands.hpp"

namespace clearbag::cli {

void add_demo_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo", "Simulated demo: a scripted pinch on a crease of a crumpled bag (tape tips); writes out/demo/outcome.json");
  auto out_dir = std::make_shared<std::string>("out/demo");
  auto seed = std::make_shared<std::uint64_t>(0);
  cmd->add_option("--out", *out_dir, "Output folder");
  cmd->add_option("--seed", *seed, "Seed of the bag state");
  cmd->callback([out_dir, seed] {
    sim::SimConfig cfg;
    cfg.bag = sim::BagState::kCrumpled;
    cfg.tips = sim::TipMaterial::kTape;
    cfg.seed = *seed;
    sim::World world(cfg);
    if (!world.prepare()) {
      std::cerr << "clearbag demo: the bag went unstable: " << world.status().reason << "\n";
      exit_code() = kExitFailure;
      return;
    }
    std::mt19937_64 rng(*seed);
    const auto g = sim::choose_spot(world, sim::PinchSpot::kCrease, rng);
    if (!g) {
      std::cout << "clearbag demo: no raised crease on this bag (seed " << *seed << ")\n";
      exit_code() = kExitNoGrasp;
      return;
    }
    const auto r = sim::run_scripted_pinch(world, *g);
    std::filesystem::create_directories(*out_dir);
    nlohmann::json j = {{"seed", *seed}, {"bag", "crumpled"}, {"tips", "tape"},
                        {"planner", "scripted (highest crease, ground truth)"},
                        {"landed_on", sim::to_string(r.label)}, {"outcome", sim::to_string(r.outcome)},
                        {"sim_s", r.sim_s}, {"wall_s", r.wall_s}};
    std::ofstream(*out_dir + "/outcome.json") << j.dump(2) << "\n";
    std::cout << "clearbag demo: crumpled bag (seed " << *seed << "), tape tips, pinch at ("
              << g->p_WG.x() << ", " << g->p_WG.y() << ") m on a " << sim::to_string(r.label)
              << ": " << sim::to_string(r.outcome) << " (" << r.sim_s << " s simulated in " << r.wall_s
              << " s). Wrote " << *out_dir << "/outcome.json\n";
  });
}

}  // namespace clearbag::cli

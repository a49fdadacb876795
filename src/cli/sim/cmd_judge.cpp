// clearbag lab judge: a sweep's cells against the paper's real trial counts.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/observations.hpp"
#include "clearbag/trials/stats.hpp"
#include "clearbag/trials/sweep.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"

namespace clearbag::cli {

namespace {

void print_table(const trials::Judgement& j) {
  std::cout << "cell                       real     sim        p_sim   p (cell)  slips real / sim "
               "share\n";
  for (const auto& c : j.cells) {
    const std::string cell = c.real.planner + "/" + c.real.tips + "/" + c.real.bag;
    std::cout << std::left << std::setw(26) << cell << " " << std::setw(8)
              << (std::to_string(c.real.successes) + "/" + std::to_string(c.real.trials)) << " "
              << std::setw(10)
              << (std::to_string(c.sim_successes) + "/" + std::to_string(c.sim_trials))
              << std::right << std::fixed << std::setprecision(3) << std::setw(6) << c.p_sim
              << std::setw(10) << std::setprecision(4) << c.p_value;
    if (c.slip_share_sim)
      std::cout << "    " << *c.real.slipped_lifting << "/" << (c.real.trials - c.real.successes)
                << " / " << std::setprecision(3) << *c.slip_share_sim;
    std::cout << "\n";
  }
  for (const auto& r : j.unmatched)
    std::cout << r.planner << "/" << r.tips << "/" << r.bag << ": no simulated trials\n";
  std::cout << "joint exact p-value " << std::setprecision(4) << j.joint_p_value
            << (j.rejected() ? ": rejected at 5 %" : ": not rejected at 5 %") << "\n";
}

}  // namespace

void add_sim_judge_command(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "judge",
      "Judge sweep folders' cells against the paper's real trial counts (exact joint test)");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto observations = std::make_shared<std::string>("results/paper_observations.json");
  auto json = std::make_shared<bool>(false);
  cmd->add_option("dirs", *dirs, "Sweep folders (their trials.jsonl are pooled)")->required();
  cmd->add_option(
      "--observations", *observations,
      "The real counts (default results/paper_observations.json, from the repository root)");
  cmd->add_flag("--json", *json, "Print the judgement as JSON");
  cmd->callback([dirs, observations, json] {
    try {
      std::vector<trials::TrialOutcome> all;
      for (const auto& d : *dirs) {
        const std::string path = d + "/trials.jsonl";
        if (!std::filesystem::is_regular_file(path))
          throw InputError("sweep folder " + d + ": no trials.jsonl");
        auto part = trials::read_trials(path);
        all.insert(all.end(), part.begin(), part.end());
      }
      const auto j =
          trials::judge(trials::summarize(all), trials::load_observations(*observations));
      if (*json)
        std::cout << trials::to_json(j).dump(2) << "\n";
      else
        print_table(j);
      exit_code() = kExitOk;
    } catch (const InputError& e) {
      std::cerr << "clearbag lab judge: " << e.what() << "\n";
      exit_code() = kExitBadInput;
    }
  });
}

}  // namespace clearbag::cli

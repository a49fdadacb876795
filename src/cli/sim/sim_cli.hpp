#pragma once
#include <CLI/CLI.hpp>
namespace clearbag::cli {
/// `clearbag sim render` and `clearbag sim realism` (cmd_sim_render.cpp).
void add_sim_render_commands(CLI::App& sim);
/// `clearbag sim choices` (cmd_sim_choices.cpp): where the classical planner lands, real vs sim.
void add_sim_choices_command(CLI::App& sim);
/// `clearbag sim aims` (cmd_sim_aims.cpp): where a planner's best proposal lands, no physics.
void add_sim_aims_command(CLI::App& sim);
}  // namespace clearbag::cli
namespace clearbag::cli {
/// `clearbag sim trial`, `sweep`, `merge` (cmd_trials.cpp, module trials).
void add_trials_subcommands(CLI::App& sim);
}  // namespace clearbag::cli

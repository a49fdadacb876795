#pragma once
#include <CLI/CLI.hpp>
namespace clearbag::cli {
/// `clearbag sim render` and `clearbag sim realism` (cmd_sim_render.cpp).
void add_sim_render_commands(CLI::App& sim);
}  // namespace clearbag::cli

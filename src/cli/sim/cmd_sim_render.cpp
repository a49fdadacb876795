// clearbag sim render / realism: placeholder registration until the renderer lands.
#include "commands.hpp"
#include "sim/sim_cli.hpp"
namespace clearbag::cli {
void add_sim_render_commands(CLI::App& sim) { (void)sim; }
}  // namespace clearbag::cli

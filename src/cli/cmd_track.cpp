// clearbag track: run the PD controller on the kinematic robot. (Owned by the control module.)
#include "commands.hpp"
namespace clearbag::cli {
void add_track_command(CLI::App& app) {
  app.add_subcommand("track", "Drive the kinematic Sawyer to a grasp pose (under construction)");
}
}  // namespace clearbag::cli

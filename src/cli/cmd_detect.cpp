// clearbag detect: run a grasp planner on image files or a data set. (Owned by the vision module.)
#include "commands.hpp"
namespace clearbag::cli {
void add_detect_command(CLI::App& app) {
  app.add_subcommand("detect", "Find grasps in RGB-D frames (under construction)");
}
}  // namespace clearbag::cli

#pragma once
// The command line as given (argv[1..]), kept by main(): what a Slurm task runs again with its
// shard (sim/cmd_cluster.cpp).
#include <string>
#include <vector>

namespace clearbag::cli {
std::vector<std::string>& command_line();
}  // namespace clearbag::cli

#pragma once
/// The clearbag command's subcommands. Each add_*_command registers one subcommand (flags and a
/// callback) on the app; the callback calls into one module and sets the exit code.

#include <CLI/CLI.hpp>

namespace clearbag::cli {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kExitOk = 0, kExitNoGrasp = 1, kExitBadInput = 2, kExitFailure = 3 };

/// Where a subcommand's callback leaves its exit code.
int& exit_code();

/// `--config FILE`: the system's configuration file (load_system_config), one spelling for every
/// command that runs the system.
CLI::Option* add_config_option(CLI::App* cmd, std::string& path);

void add_config_command(CLI::App& app);  // the system's configuration (system_config.hpp)
void add_detect_command(CLI::App& app);  // vision
void add_track_command(CLI::App& app);   // control
void add_bench_command(CLI::App& app);   // every module's figures
#ifdef CLEARBAG_HAVE_ARUCO
void add_calibrate_command(CLI::App& app);  // calib
#endif
#ifdef CLEARBAG_HAVE_LEARN
void add_train_command(CLI::App& app);  // learn
void add_eval_command(CLI::App& app);   // learn
#endif
#ifdef CLEARBAG_HAVE_SIM
void add_sim_command(CLI::App& app);   // sim + trials
void add_demo_command(CLI::App& app);  // trials
void add_lab_command(CLI::App& app);   // sim research and calibration
#endif

}  // namespace clearbag::cli

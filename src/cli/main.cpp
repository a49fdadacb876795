// clearbag: the command-line front door. Thin: parses flags and calls one module per subcommand.
#include <spdlog/spdlog.h>

#include <iostream>

#include "clearbag/core/errors.hpp"
#include "command_line.hpp"
#include "commands.hpp"

namespace clearbag::cli {
int& exit_code() {
  static int code = kExitOk;
  return code;
}
std::vector<std::string>& command_line() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace clearbag::cli

int main(int argc, char** argv) {
  using namespace clearbag::cli;
  command_line().assign(argv + 1, argv + argc);
  CLI::App app{"clearbag: vision and control for grasping clear plastic bags"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "clearbag 0.1.0");
  // The user's commands first; the simulation's research commands last, in their own group.
#ifdef CLEARBAG_HAVE_SIM
  add_demo_command(app);
#endif
  add_detect_command(app);
  add_track_command(app);
#ifdef CLEARBAG_HAVE_SIM
  add_sim_command(app);
#endif
#ifdef CLEARBAG_HAVE_ARUCO
  add_calibrate_command(app);
#endif
#ifdef CLEARBAG_HAVE_LEARN
  add_train_command(app);
  add_eval_command(app);
#endif
  add_config_command(app);
  add_bench_command(app);
#ifdef CLEARBAG_HAVE_SIM
  add_lab_command(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const clearbag::InputError& e) {
    std::cerr << "clearbag: bad input: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "clearbag: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return exit_code();
}

#include "clearbag/sim/mujoco_errors.hpp"

#include <mujoco/mujoco.h>

#include <cstdio>
#include <mutex>
#include <string>

namespace clearbag::sim {
namespace {

// MuJoCo's engine is C built with unwind tables (.eh_frame), so an exception thrown here unwinds
// through it to the caller of mj_step & co.; the handler must not return (MuJoCo's contract).
[[noreturn]] void throw_mujoco_error(const char* msg) {
  throw MujocoError(std::string("MuJoCo error: ") + (msg ? msg : "(no message)"));
}

// To stderr, one line: stdout carries the CLI's JSON records.
void log_mujoco_warning(const char* msg) {
  std::fprintf(stderr, "clearbag sim: MuJoCo warning: %s\n", msg ? msg : "(no message)");
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throw_mujoco_error;
    mju_user_warning = log_mujoco_warning;
  });
}

}  // namespace clearbag::sim

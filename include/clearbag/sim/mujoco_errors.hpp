#pragma once
/// MuJoCo's error and warning handlers for clearbag.
///
/// MuJoCo 2.2.2's own handlers print to stdout (where `clearbag sim trial` writes its JSON record),
/// append to MUJOCO_LOG.TXT in the working directory and, on a fatal error, print "Press Enter to
/// exit ...", wait on stdin and call exit(1): a hang on a terminal, and the end of every worker of
/// a sweep at once. install_mujoco_handlers() replaces both, once per process (World's constructor
/// calls it): a fatal error throws MujocoError, a warning becomes one line on stderr. The World
/// also counts MuJoCo's warnings in mjData and reports a warned step as unstable (WorldStatus).

#include <stdexcept>

namespace clearbag::sim {

/// A fatal MuJoCo error (stack overflow, allocation failure, a bad call). The message is MuJoCo's,
/// prefixed "MuJoCo error: ". The mjData it happened in is left mid-step: reset it before reuse.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Install the handlers, once per process (later calls do nothing; thread-safe).
void install_mujoco_handlers();

}  // namespace clearbag::sim

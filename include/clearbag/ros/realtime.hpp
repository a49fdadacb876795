#pragma once
/// Real-time scheduling for the command thread: SCHED_FIFO at a priority, and the process's
/// memory locked (mlockall) so a page fault never delays a command. Both need privileges that a
/// robot PC grants through /etc/security/limits.conf (rtprio, memlock; docs/robot.md); without
/// them the calls fail and the caller warns and runs at normal priority.

#include <string>
#include <thread>

namespace clearbag::ros {

/// What was granted. `error` names what was refused and why ("" when everything was granted).
struct RealtimeResult {
  bool fifo = false;    ///< SCHED_FIFO granted
  bool locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) granted
  std::string error;
};

/// Gives `thread` SCHED_FIFO priority `priority` (1..99) and locks the process's memory.
/// priority 0: nothing is asked for (both false, no error).
RealtimeResult make_realtime(std::thread& thread, int priority);

}  // namespace clearbag::ros

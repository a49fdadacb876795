#include "clearbag/ros/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace clearbag::ros {

RealtimeResult make_realtime(std::thread& thread, int priority) {
  RealtimeResult r;
  if (priority <= 0) return r;
  sched_param sp{};
  sp.sched_priority = priority;
  const int err = pthread_setschedparam(thread.native_handle(), SCHED_FIFO, &sp);
  r.fifo = err == 0;
  if (!r.fifo)
    r.error = "SCHED_FIFO priority " + std::to_string(priority) + " refused (" +
              std::strerror(err) + "; rtprio limit)";
  r.locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (!r.locked) {
    const int e = errno;
    r.error += std::string(r.error.empty() ? "" : "; ") + "mlockall refused (" + std::strerror(e) +
               "; memlock limit)";
  }
  return r;
}

}  // namespace clearbag::ros

// Gaps between the command thread's cycles at 100 Hz with both cores busy, with and without
// SCHED_FIFO + mlockall (clearbag::ros::make_realtime, the control node's own call).
//
//   build/command_gaps [seconds] [priority] [load_nice]   (prints one JSON line per mode)
//
// The load is two busy processes (one per core) at normal priority, started and stopped by PID
// here. The thread sleeps to the next period (std::this_thread::sleep_until, as RosRobot's
// command loop) and records the time between wake-ups.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "clearbag/ros/realtime.hpp"

namespace {
double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void measure(double seconds, int priority, const char* mode) {
  std::vector<double> gaps_ms;
  std::string error;
  bool fifo = false;
  std::thread t([&] {
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::milliseconds(10);
    auto next = clock::now() + period;
    auto last = clock::now();
    const auto end =
        last + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(seconds));
    while (clock::now() < end) {
      std::this_thread::sleep_until(next);
      const auto now = clock::now();
      gaps_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
      last = now;
      next += period;
      if (now > next + 5 * period) next = now + period;
    }
  });
  if (priority > 0) {
    const clearbag::ros::RealtimeResult r = clearbag::ros::make_realtime(t, priority);
    fifo = r.fifo;
    error = r.error;
  }
  t.join();
  std::printf(
      "{\"mode\": \"%s\", \"sched_fifo\": %s, \"error\": \"%s\", \"rate_hz\": 100, \"gaps\": %zu, "
      "\"p50_ms\": %.3f, \"p99_ms\": %.3f, \"p999_ms\": %.3f, \"max_ms\": %.3f}\n",
      mode, fifo ? "true" : "false", error.c_str(), gaps_ms.size(), percentile(gaps_ms, 0.5),
      percentile(gaps_ms, 0.99), percentile(gaps_ms, 0.999), percentile(gaps_ms, 1.0));
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  const int priority = argc > 2 ? std::atoi(argv[2]) : 10;
  const int load_nice = argc > 3 ? std::atoi(argv[3]) : 0;  // niceness of the load processes
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  std::vector<pid_t> load;
  for (long i = 0; i < cores; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      if (load_nice != 0 && nice(load_nice) == -1) std::perror("nice");
      volatile unsigned long x = 0;
      for (;;) x = x + 1;
    }
    load.push_back(pid);
  }
  measure(seconds, 0, "normal");
  measure(seconds, priority, "sched_fifo");
  for (pid_t pid : load) kill(pid, SIGKILL);
  for (pid_t pid : load) waitpid(pid, nullptr, 0);
  return 0;
}

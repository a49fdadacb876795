// The step profile (World::set_step_profiling): MuJoCo's timers and the step's counters.
#include <algorithm>
#include <mutex>

#include "clearbag/sim/world.hpp"
#include "world_internal.hpp"

namespace clearbag::sim {

namespace {
mjtNum mujoco_clock() { return detail::now_s(); }

// mjcb_time is process-wide: it stays set while any World profiles (sweep workers profile
// side by side) and is cleared when the last one stops, so unprofiled runs read no clock.
std::mutex profiling_mutex;
int profiling_worlds = 0;
void count_profiling_world(int delta) {
  std::lock_guard<std::mutex> lock(profiling_mutex);
  profiling_worlds += delta;
  mjcb_time = profiling_worlds > 0 ? mujoco_clock : nullptr;
}
}  // namespace

StepStats& StepStats::operator+=(const StepStats& o) {
  steps += o.steps, ncon += o.ncon, nefc += o.nefc, solver_iter += o.solver_iter;
  max_ncon = std::max(max_ncon, o.max_ncon), max_nefc = std::max(max_nefc, o.max_nefc);
  max_solver_iter = std::max(max_solver_iter, o.max_solver_iter);
  for (int i = 0; i < mjNTIMER; ++i) timer_s[i] += o.timer_s[i];
  step_s += o.step_s, capture_s += o.capture_s;
  return *this;
}

StepStats World::take_step_stats() {
  StepStats s = stats_;
  stats_ = StepStats{};
  return s;
}

void World::set_step_profiling(bool on) {
  if (on != profiling_) count_profiling_world(on ? 1 : -1);
  profiling_ = on;
  stats_ = StepStats{};
}

}  // namespace clearbag::sim

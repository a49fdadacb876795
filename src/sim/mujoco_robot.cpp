#include "clearbag/sim/mujoco_robot.hpp"

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

MujocoRobot::MujocoRobot(World& world, double control_period_s, double max_time_s)
    : world_(world), max_time_s_(max_time_s) {
  if (!(control_period_s > 0) || !std::isfinite(control_period_s))
    throw ConfigError("MujocoRobot: control_period_s must be positive, got " +
                      std::to_string(control_period_s));
  steps_per_cycle_ =
      std::max(1, static_cast<int>(std::lround(control_period_s / world.timestep_s())));
}

bool MujocoRobot::wait_for_next_cycle() {
  if (world_.status().unstable || world_.time_s() >= max_time_s_) return false;
  const bool ok = world_.step(steps_per_cycle_);
  if (on_cycle_) on_cycle_();
  return ok;
}

}  // namespace clearbag::sim

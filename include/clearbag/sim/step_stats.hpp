#pragma once
/// Cost counters of the simulation step (World::set_step_profiling).

#include <mujoco/mujoco.h>

namespace clearbag::sim {

/// Cost counters of World::step (profiling, off by default: World::set_step_profiling). Counting
/// reads what MuJoCo already computed and changes nothing in the physics.
struct StepStats {
  long steps = 0;
  long ncon = 0, nefc = 0, solver_iter = 0;  ///< sums over the steps (divide by steps for means)
  int max_ncon = 0, max_nefc = 0, max_solver_iter = 0;
  /// MuJoCo's own timers summed over the steps [s] (index mjtTimer; only while profiling, through
  /// mjcb_time: position (kinematics, inertia, collision, make), velocity, actuation,
  /// acceleration, constraint (the solver)).
  double timer_s[mjNTIMER] = {};
  double step_s = 0;  ///< whole World::step time [s] (MuJoCo + controls + capture + checks)
  double capture_s =
      0;  ///< World's own per-step bookkeeping: controls, capture model, stability [s]
  StepStats& operator+=(const StepStats& o);  ///< sums, and the larger maxima
};

}  // namespace clearbag::sim

#pragma once
// Helpers shared by the World's source files (src/sim/world*.cpp, capture_model.cpp, ...): MuJoCo
// id lookup, vector reads, the wall clock of the step profile, the compiled-model cache and the
// mjData pool. Not installed.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <string>

namespace clearbag::sim::detail {

/// The id of the named element; runtime_error naming it when the model has none.
int require_id(const mjModel* m, mjtObj type, const std::string& name);

inline Eigen::Vector3d vec3(const mjtNum* p) { return {p[0], p[1], p[2]}; }

/// Steady-clock seconds (the step profile's clock).
inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A private copy of the model compiled from `xml` (worlds of one MJCF text share one compilation).
mjModel* compiled_model_copy(const std::string& xml);

/// An mjData for model `m` whose MJCF hashes to `key`: a spare of the process's pool reset to
/// mj_makeData's state, or a new one. give_data returns it to the pool.
mjData* take_data(std::size_t key, const mjModel* m);
void give_data(std::size_t key, mjData* d);

}  // namespace clearbag::sim::detail

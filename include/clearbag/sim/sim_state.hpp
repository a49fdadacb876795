#pragma once
/// A saved world state (World::save_state / restore_state) and its binary file form.

#include <string>
#include <string_view>
#include <vector>

#include "clearbag/core/robot.hpp"
#include "clearbag/sim/capture_state.hpp"

namespace clearbag::sim {

/// Everything needed to put the world back exactly where it was.
struct SimState {
  double time_s = 0;
  std::vector<double> qpos, qvel, act, mocap_pos, mocap_quat, ctrl;
  std::vector<unsigned char> eq_active;
  std::vector<int> eq_obj2id;
  std::vector<double> eq_data;
  std::vector<double>
      tendon_range;  ///< the film's link limits (set per seed while inserting the ball)
  std::vector<double> qacc_warmstart;  ///< the solver's warm start (exact replay)
  double ball_radius_m = 0;
  JointVector qdot_cmd = JointVector::Zero();
  double gripper_target_m = 0, gripper_cmd_m = 0, gripper_force_n = 0;
  CaptureState capture;
  /// Binary file I/O (throws InputError naming the file on failure or size mismatch). save writes
  /// atomically (durable_file.hpp); the bytes end in a checksum that load verifies first.
  void save(const std::string& path) const;
  static SimState load(const std::string& path);
  /// The file's bytes, and back (`path` names the source in messages): the reader that load uses.
  std::string to_bytes() const;
  static SimState from_bytes(std::string_view bytes, const std::string& path);
};

}  // namespace clearbag::sim

// The settled-state cache file reader (sim/world.hpp SimState::load): whatever loads saves and
// loads back field for field identical. (That a loaded state fits the model is checked when it is
// restored, World::restore_state, which needs a MuJoCo model and is not fuzzed here.)
#include <cstring>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/world.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("in.state", data, size);
  sim::SimState s;
  try {
    s = sim::SimState::load(path);
  } catch (const InputError&) {
    return 0;
  }
  const std::string out = (fuzz::scratch_dir() / "out.state").string();
  s.save(out);
  const sim::SimState t = sim::SimState::load(out);
  FUZZ_CHECK(same_bits(t.time_s, s.time_s));
  FUZZ_CHECK(same_bits(t.qpos, s.qpos) && same_bits(t.qvel, s.qvel) && same_bits(t.act, s.act));
  FUZZ_CHECK(same_bits(t.mocap_pos, s.mocap_pos) && same_bits(t.mocap_quat, s.mocap_quat));
  FUZZ_CHECK(same_bits(t.ctrl, s.ctrl) && same_bits(t.eq_active, s.eq_active));
  FUZZ_CHECK(same_bits(t.eq_obj2id, s.eq_obj2id) && same_bits(t.eq_data, s.eq_data));
  FUZZ_CHECK(same_bits(t.tendon_range, s.tendon_range));
  FUZZ_CHECK(same_bits(t.qacc_warmstart, s.qacc_warmstart));
  FUZZ_CHECK(same_bits(t.ball_radius_m, s.ball_radius_m));
  FUZZ_CHECK(same_bits(t.gripper_target_m, s.gripper_target_m));
  FUZZ_CHECK(same_bits(t.gripper_cmd_m, s.gripper_cmd_m));
  FUZZ_CHECK(same_bits(t.gripper_force_n, s.gripper_force_n));
  for (int i = 0; i < kArmDof; ++i) FUZZ_CHECK(same_bits(t.qdot_cmd[i], s.qdot_cmd[i]));
  return 0;
}

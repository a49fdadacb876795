// The settled-state cache file reader (sim/sim_state.hpp SimState::from_bytes, which
// SimState::load runs on the file's bytes): a checksum trailer (core/durable_file.hpp
// open_sealed), then the fields. Each input is tried as it is and again resealed: its last 16
// bytes replaced by the trailer its other bytes imply (a mutated file almost never matches its
// checksum, and the fields behind it are what needs exercising). Whatever loads serialises back to
// exactly the bytes it came from and loads to the same state, and the same bytes with any one
// payload byte changed are refused. (That a loaded state fits the model is checked when it is
// restored, World::restore_state, which needs a MuJoCo model and is not fuzzed here.)
#include <cstring>
#include <string_view>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/sim_state.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
constexpr std::size_t kTrailerBytes = 16;  // FNV-1a 64 of the payload, then its length

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_state(const sim::SimState& t, const sim::SimState& s) {
  bool same = same_bits(t.time_s, s.time_s) && same_bits(t.qpos, s.qpos) &&
              same_bits(t.qvel, s.qvel) && same_bits(t.act, s.act) &&
              same_bits(t.mocap_pos, s.mocap_pos) && same_bits(t.mocap_quat, s.mocap_quat) &&
              same_bits(t.ctrl, s.ctrl) && same_bits(t.eq_active, s.eq_active) &&
              same_bits(t.eq_obj2id, s.eq_obj2id) && same_bits(t.eq_data, s.eq_data) &&
              same_bits(t.tendon_range, s.tendon_range) &&
              same_bits(t.qacc_warmstart, s.qacc_warmstart) &&
              same_bits(t.ball_radius_m, s.ball_radius_m) &&
              same_bits(t.gripper_target_m, s.gripper_target_m) &&
              same_bits(t.gripper_cmd_m, s.gripper_cmd_m) &&
              same_bits(t.gripper_force_n, s.gripper_force_n);
  for (int i = 0; i < kArmDof; ++i) same = same && same_bits(t.qdot_cmd[i], s.qdot_cmd[i]);
  return same;
}

void check(std::string_view bytes) {
  sim::SimState s;
  try {
    s = sim::SimState::from_bytes(bytes, "fuzz.state");
  } catch (const InputError&) {
    return;
  }
  // The format has one byte form per state: what loads is what save writes.
  const std::string again = s.to_bytes();
  FUZZ_CHECK(again == bytes);
  FUZZ_CHECK(same_state(sim::SimState::from_bytes(again, "fuzz-roundtrip.state"), s));
  // A damaged payload byte never loads (FNV-1a changes with any one byte changed).
  std::string damaged(bytes);
  const std::size_t k = (bytes.size() - kTrailerBytes) / 2;
  damaged[k] = static_cast<char>(damaged[k] ^ 0x20);
  bool refused = false;
  try {
    sim::SimState::from_bytes(damaged, "fuzz-damaged.state");
  } catch (const InputError&) {
    refused = true;
  }
  FUZZ_CHECK(refused);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  check(bytes);
  if (size >= kTrailerBytes)
    check(seal_with_checksum(std::string(bytes.substr(0, size - kTrailerBytes))));
  return 0;
}

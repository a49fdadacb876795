// Saving and restoring the world's state (bit for bit), and the state's binary file form.
#include "clearbag/sim/sim_state.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <thread>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

SimState World::save_state() const {
  SimState s;
  s.time_s = d_->time;
  s.qpos.assign(d_->qpos, d_->qpos + m_->nq);
  s.qvel.assign(d_->qvel, d_->qvel + m_->nv);
  s.act.assign(d_->act, d_->act + m_->na);
  s.mocap_pos.assign(d_->mocap_pos, d_->mocap_pos + 3 * m_->nmocap);
  s.mocap_quat.assign(d_->mocap_quat, d_->mocap_quat + 4 * m_->nmocap);
  s.ctrl.assign(d_->ctrl, d_->ctrl + m_->nu);
  s.eq_active.assign(m_->eq_active, m_->eq_active + m_->neq);
  s.eq_obj2id.assign(m_->eq_obj2id, m_->eq_obj2id + m_->neq);
  s.eq_data.assign(m_->eq_data, m_->eq_data + mjNEQDATA * m_->neq);
  s.tendon_range.assign(m_->tendon_range, m_->tendon_range + 2 * m_->ntendon);
  s.qacc_warmstart.assign(d_->qacc_warmstart, d_->qacc_warmstart + m_->nv);
  s.ball_radius_m = m_->geom_size[3 * ball_geom_];
  s.qdot_cmd = qdot_cmd_;
  s.gripper_target_m = gripper_target_m_;
  s.gripper_cmd_m = gripper_cmd_m_;
  s.gripper_force_n = gripper_force_n_;
  s.capture = capture_;
  return s;
}

void World::restore_state(const SimState& s) {
  // Every array copied into the model below must have the model's size.
  if (static_cast<int>(s.qpos.size()) != m_->nq || static_cast<int>(s.qvel.size()) != m_->nv ||
      static_cast<int>(s.act.size()) != m_->na || static_cast<int>(s.ctrl.size()) != m_->nu ||
      static_cast<int>(s.mocap_pos.size()) != 3 * m_->nmocap ||
      static_cast<int>(s.mocap_quat.size()) != 4 * m_->nmocap ||
      static_cast<int>(s.eq_active.size()) != m_->neq ||
      static_cast<int>(s.eq_obj2id.size()) != m_->neq ||
      static_cast<int>(s.eq_data.size()) != mjNEQDATA * m_->neq ||
      static_cast<int>(s.tendon_range.size()) != 2 * m_->ntendon)
    throw InputError("World::restore_state: the state is for another model (nq " +
                     std::to_string(s.qpos.size()) + ", expected " + std::to_string(m_->nq) + ")");
  mj_resetData(m_, d_);
  d_->time = s.time_s;
  std::copy(s.qpos.begin(), s.qpos.end(), d_->qpos);
  std::copy(s.qvel.begin(), s.qvel.end(), d_->qvel);
  std::copy(s.act.begin(), s.act.end(), d_->act);
  std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), d_->mocap_pos);
  std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), d_->mocap_quat);
  std::copy(s.ctrl.begin(), s.ctrl.end(), d_->ctrl);
  std::copy(s.eq_active.begin(), s.eq_active.end(), m_->eq_active);
  std::copy(s.eq_obj2id.begin(), s.eq_obj2id.end(), m_->eq_obj2id);
  std::copy(s.eq_data.begin(), s.eq_data.end(), m_->eq_data);
  std::copy(s.tendon_range.begin(), s.tendon_range.end(), m_->tendon_range);
  if (static_cast<int>(s.qacc_warmstart.size()) == m_->nv)
    std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d_->qacc_warmstart);
  m_->geom_size[3 * ball_geom_] = s.ball_radius_m;
  qdot_cmd_ = s.qdot_cmd;
  gripper_target_m_ = s.gripper_target_m;
  gripper_cmd_m_ = s.gripper_cmd_m;
  gripper_force_n_ = s.gripper_force_n;
  capture_ = s.capture;
  closing_ = gripper_cmd_m_ < gripper_opening_m() - 0.001 || capture_.decided;
  status_ = WorldStatus{};
  mj_forward(m_, d_);
  // mj_forward writes normalised quaternions back into qpos (the ball's free joint); keep the
  // saved values bit for bit so that a restored state steps exactly like the one it came from.
  std::copy(s.qpos.begin(), s.qpos.end(), d_->qpos);
  if (static_cast<int>(s.qacc_warmstart.size()) == m_->nv)  // mj_forward may overwrite it too
    std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d_->qacc_warmstart);
}

namespace {
template <class T>
void write_vec(std::ostream& f, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_vec(std::istream& f, std::vector<T>& v, const std::string& path) {
  std::uint64_t n = 0;
  f.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!f || n > (1u << 24)) throw InputError("SimState: corrupt state file " + path);
  // The bytes must be in the file before the vector is sized by a length read from it.
  const std::streamoff here = f.tellg();
  f.seekg(0, std::ios::end);
  const std::streamoff left = f.tellg() - here;
  f.seekg(here);
  if (left < 0 || n > static_cast<std::uint64_t>(left) / sizeof(T))
    throw InputError("SimState: truncated state file " + path);
  v.resize(n);
  f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!f) throw InputError("SimState: truncated state file " + path);
}
constexpr std::uint32_t kStateMagic = 0xC1EA5B03;  // 03: a checksum trailer (durable_file.hpp)
}  // namespace

std::string SimState::to_bytes() const {
  // The capture state is not saved: cached states are taken with the gripper open.
  std::ostringstream f(std::ios::binary);
  f.write(reinterpret_cast<const char*>(&kStateMagic), sizeof kStateMagic);
  f.write(reinterpret_cast<const char*>(&time_s), sizeof time_s);
  write_vec(f, qpos), write_vec(f, qvel), write_vec(f, act), write_vec(f, mocap_pos);
  write_vec(f, mocap_quat), write_vec(f, ctrl), write_vec(f, eq_active), write_vec(f, eq_obj2id);
  write_vec(f, eq_data);
  write_vec(f, tendon_range);
  write_vec(f, qacc_warmstart);
  std::vector<double> extra = {ball_radius_m, gripper_target_m, gripper_cmd_m, gripper_force_n};
  for (int i = 0; i < kArmDof; ++i) extra.push_back(qdot_cmd[i]);
  write_vec(f, extra);
  return seal_with_checksum(f.str());
}

SimState SimState::from_bytes(std::string_view bytes, const std::string& path) {
  // The checksum first: a torn or damaged file is refused before any field is read from it.
  const std::string_view payload = open_sealed(bytes, "SimState: " + path);
  std::istringstream f(std::string(payload), std::ios::binary);
  std::uint32_t magic = 0;
  f.read(reinterpret_cast<char*>(&magic), sizeof magic);
  if (magic != kStateMagic) throw InputError("SimState: " + path + " is not a clearbag state file");
  SimState s;
  f.read(reinterpret_cast<char*>(&s.time_s), sizeof s.time_s);
  read_vec(f, s.qpos, path), read_vec(f, s.qvel, path), read_vec(f, s.act, path);
  read_vec(f, s.mocap_pos, path), read_vec(f, s.mocap_quat, path), read_vec(f, s.ctrl, path);
  read_vec(f, s.eq_active, path), read_vec(f, s.eq_obj2id, path), read_vec(f, s.eq_data, path);
  read_vec(f, s.tendon_range, path), read_vec(f, s.qacc_warmstart, path);
  std::vector<double> extra;
  read_vec(f, extra, path);
  if (extra.size() != 4 + kArmDof) throw InputError("SimState: corrupt state file " + path);
  if (f.peek() != std::char_traits<char>::eof())
    throw InputError("SimState: trailing bytes in " + path);
  s.ball_radius_m = extra[0], s.gripper_target_m = extra[1], s.gripper_cmd_m = extra[2];
  s.gripper_force_n = extra[3];
  for (int i = 0; i < kArmDof; ++i) s.qdot_cmd[i] = extra[4 + i];
  return s;
}

void SimState::save(const std::string& path) const {
  // Written beside the target and renamed over it: a sweep worker (or another sweep task sharing
  // the cache) that reads the file meanwhile sees no file or the whole of it, never a part; two
  // that settle the same seed write the same bytes, and the last rename wins.
  write_file_atomically(path, to_bytes());
}

SimState SimState::load(const std::string& path) { return from_bytes(read_whole_file(path), path); }

}  // namespace clearbag::sim

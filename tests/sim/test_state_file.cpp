// The settled-state cache file: bytes round-trip bit for bit, and a torn or damaged file is
// refused (InputError naming it) before any field is read, so prepare() settles afresh instead.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/sim/world.hpp"
#include "common/test_util.hpp"

namespace fs = std::filesystem;
using namespace clearbag;

namespace {
sim::SimState sample_state() {
  sim::SimState s;
  s.time_s = 1.25;
  s.qpos = {0.1, -0.2, 0.3, 1e-9};
  s.qvel = {0.0, 2.5};
  s.mocap_pos = {1, 2, 3};
  s.mocap_quat = {1, 0, 0, 0};
  s.eq_active = {1, 0};
  s.eq_obj2id = {4, -1};
  s.eq_data = std::vector<double>(11, 0.5);
  s.tendon_range = {0.01, 0.02};
  s.qacc_warmstart = {3.0, -4.0};
  s.ball_radius_m = 0.02;
  s.gripper_force_n = 7.0;
  s.qdot_cmd[2] = 0.125;
  return s;
}
}  // namespace

TEST(StateFile, BytesRoundTripExactlyThroughSaveAndLoad) {
  const auto dir = test::temp_dir("state_file");
  const auto s = sample_state();
  const std::string path = (dir / "bag_flat_s0.state").string();
  s.save(path);
  const auto back = sim::SimState::load(path);
  EXPECT_EQ(back.to_bytes(), s.to_bytes());
  EXPECT_EQ(back.qpos, s.qpos);
  EXPECT_EQ(back.eq_obj2id, s.eq_obj2id);
  EXPECT_EQ(back.qdot_cmd, s.qdot_cmd);
  EXPECT_EQ(back.gripper_force_n, s.gripper_force_n);
  fs::remove_all(dir);
}

TEST(StateFile, EveryTruncationAndAFlippedByteAreRefusedNamingTheFile) {
  const std::string bytes = sample_state().to_bytes();
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_NE(test::input_error([&] {
                sim::SimState::from_bytes(bytes.substr(0, n), "cache/x.state");
              }).find("cache/x.state"),
              std::string::npos)
        << n << " of " << bytes.size() << " bytes";
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    EXPECT_THROW(sim::SimState::from_bytes(bad, "x"), InputError) << "byte " << i;
  }
  // A sealed payload that is not a state (the checksum holds, the magic does not).
  EXPECT_THROW(sim::SimState::from_bytes(seal_with_checksum("not a state"), "x"), InputError);
}

// Two processes saving the same seed's state into one cache (two array tasks on a shared
// filesystem) while a third loads it: every load sees one writer's whole file, never a mix or a
// part.
TEST(StateFile, TwoWritersOfOneCacheFileAndAReaderNeverSeeAPartOfIt) {
  const auto dir = test::temp_dir("state_race");
  const std::string path = (dir / "bag_flat_s0.state").string();
  auto a = sample_state(), b = sample_state();
  b.qpos.assign(5000, 0.25);  // a bigger file: its write takes longer than one page
  a.qpos.assign(5000, -0.5);
  a.save(path);
  std::vector<pid_t> writers;
  for (const auto* s : {&a, &b}) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      for (int i = 0; i < 200; ++i) s->save(path);
      ::_exit(0);
    }
    writers.push_back(pid);
  }
  const std::string bytes_a = a.to_bytes(), bytes_b = b.to_bytes();
  int loads = 0;
  auto running = [&] {
    for (const pid_t p : writers)
      if (::waitpid(p, nullptr, WNOHANG) == 0) return true;
    return false;
  };
  while (running() || loads == 0) {
    const std::string got = sim::SimState::load(path).to_bytes();  // throws on a part
    EXPECT_TRUE(got == bytes_a || got == bytes_b);
    ++loads;
  }
  for (const pid_t p : writers) ::waitpid(p, nullptr, 0);
  std::cout << "[ race ] " << loads << " loads while two processes saved 200 times each\n";
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) ++files, (void)e;
  EXPECT_EQ(files, 1) << "a temporary file was left";
  fs::remove_all(dir);
}

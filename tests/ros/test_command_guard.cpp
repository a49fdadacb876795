// The command guard: every command that reaches the arm is finite and within the limits, and the
// latched safe stop fires on stale states, NaN, limit violations and requests.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/command_guard.hpp"
#include "common/test_util.hpp"

namespace cr = clearbag::ros;
using clearbag::JointVector;

namespace {
struct Sawyer {
  clearbag::RobotDescription d = clearbag::sawyer_description();
  cr::CommandGuard make(cr::CommandGuardConfig c = {}) const {
    return cr::CommandGuard(c, d.lower_limits(), d.upper_limits(), d.velocity_limits());
  }
};
cr::GuardInput input(double now, const JointVector& q, const JointVector& qdot) {
  cr::GuardInput in;
  in.now_s = now;
  in.state = clearbag::JointState{};
  in.state->q_rad = q;
  in.state_received_s = now - 0.005;
  in.qdot_rad_s = qdot;
  in.command_received_s = now - 0.005;
  return in;
}
}  // namespace

TEST(CommandGuard, PassesAFeasibleCommandUnchanged) {
  Sawyer s;
  auto g = s.make();
  JointVector qdot = 0.1 * JointVector::Ones();
  auto out = g.step(input(1.0, s.d.q_neutral, qdot));
  EXPECT_EQ(out.status, cr::GuardStatus::kOk);
  EXPECT_TRUE(out.publish);
  EXPECT_EQ(out.qdot_rad_s, qdot);
}

TEST(CommandGuard, ScalesOverLimitCommandsKeepingTheirDirection) {
  Sawyer s;
  cr::CommandGuardConfig full;
  full.velocity_scale = 1.0;  // the paper's speeds: Sawyer's whole limits
  auto g = s.make(full);
  JointVector qdot = JointVector::Zero();
  qdot[0] = 2 * s.d.velocity_limits()[0];
  qdot[1] = 0.1;
  auto out = g.step(input(1.0, s.d.q_neutral, qdot));
  EXPECT_EQ(out.status, cr::GuardStatus::kClamped);
  EXPECT_NEAR(out.qdot_rad_s[0], s.d.velocity_limits()[0], 1e-12);
  EXPECT_NEAR(out.qdot_rad_s[1], 0.05, 1e-12);  // same direction: scaled by the same 1/2
}

TEST(CommandGuard, RandomAdversarialInputNeverYieldsNanOrOverLimit) {
  Sawyer s;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double specials[] = {nan, inf, -inf, 1e300, -1e300, 0.0};
  int stops = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    auto g = s.make();
    JointVector q = s.d.q_neutral, qdot;
    for (int j = 0; j < 7; ++j) {
      q[j] += 4.0 * u(rng);
      qdot[j] = 10.0 * u(rng);
      if (u(rng) > 0.8) qdot[j] = specials[trial % 6];
      if (u(rng) > 0.95) q[j] = specials[(trial + 1) % 6];
    }
    auto in = input(1.0, q, qdot);
    if (u(rng) > 0.7) in.state_received_s = 1.0 - 0.5;  // stale
    auto out = g.step(in);
    ASSERT_TRUE(out.qdot_rad_s.allFinite());
    for (int j = 0; j < 7; ++j) ASSERT_LE(std::abs(out.qdot_rad_s[j]), s.d.velocity_limits()[j]);
    if (cr::is_stopped(out.status)) {
      ++stops;
      EXPECT_EQ(out.qdot_rad_s, JointVector::Zero());
    }
  }
  EXPECT_GT(stops, 100);  // the generator does produce stop cases
}

TEST(CommandGuard, StaleJointStateLatchesStopThenGoesQuiet) {
  Sawyer s;
  cr::CommandGuardConfig c;
  c.joint_state_timeout_s = 0.1;
  c.stop_hold_s = 0.1;
  auto g = s.make(c);
  JointVector qdot = 0.2 * JointVector::Ones();
  auto in = input(1.0, s.d.q_neutral, qdot);
  in.state_received_s = 0.95;
  EXPECT_EQ(g.step(in).status, cr::GuardStatus::kOk);
  in.now_s = 1.06;  // state now 0.11 s old
  in.command_received_s = 1.055;
  auto out = g.step(in);
  EXPECT_EQ(out.status, cr::GuardStatus::kStoppedStaleJointState);
  EXPECT_TRUE(out.publish);
  EXPECT_EQ(out.qdot_rad_s, JointVector::Zero());
  // A fresh state does not clear the latch.
  in.now_s = 1.1;
  in.state_received_s = 1.099;
  in.command_received_s = 1.099;
  out = g.step(in);
  EXPECT_EQ(out.status, cr::GuardStatus::kStoppedStaleJointState);
  EXPECT_TRUE(out.publish);  // 0.04 s into the hold
  in.now_s = 1.2;
  EXPECT_FALSE(g.step(in).publish);  // held 0.14 s > stop_hold_s: quiet
  g.reset();
  in.now_s = 1.2;
  in.state_received_s = 1.199;
  in.command_received_s = 1.199;
  EXPECT_EQ(g.step(in).status, cr::GuardStatus::kOk);
}

TEST(CommandGuard, NoJointStateEverIsAStop) {
  Sawyer s;
  auto g = s.make();
  cr::GuardInput in;
  in.now_s = 0.5;
  EXPECT_EQ(g.step(in).status, cr::GuardStatus::kStoppedStaleJointState);
}

TEST(CommandGuard, NanCommandAndLimitViolationStop) {
  Sawyer s;
  auto g = s.make();
  JointVector qdot = JointVector::Zero();
  qdot[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(g.step(input(1.0, s.d.q_neutral, qdot)).status, cr::GuardStatus::kStoppedNonFinite);
  auto g2 = s.make();
  JointVector q = s.d.q_neutral;
  q[1] = s.d.upper_limits()[1] + 0.05;
  EXPECT_EQ(g2.step(input(1.0, q, JointVector::Zero())).status,
            cr::GuardStatus::kStoppedLimitViolation);
  auto g3 = s.make();
  auto in = input(1.0, s.d.q_neutral, JointVector::Zero());
  in.stop_requested = true;
  EXPECT_EQ(g3.step(in).status, cr::GuardStatus::kStoppedRequested);
}

TEST(CommandGuard, NearAPositionLimitOnlyMotionAwayFromItPasses) {
  Sawyer s;
  auto g = s.make();
  JointVector q = s.d.q_neutral;
  q[3] = s.d.upper_limits()[3] - 0.01;  // inside the 0.02 rad margin
  JointVector toward = JointVector::Zero(), away = JointVector::Zero();
  toward[3] = 0.5;
  away[3] = -0.5;
  auto out = g.step(input(1.0, q, toward));
  EXPECT_EQ(out.status, cr::GuardStatus::kNearLimit);
  EXPECT_EQ(out.qdot_rad_s[3], 0.0);
  out = g.step(input(1.0, q, away));
  EXPECT_EQ(out.status, cr::GuardStatus::kOk);
  EXPECT_EQ(out.qdot_rad_s[3], -0.5);
}

TEST(CommandGuard, OldControllerCommandBecomesZeroWithoutStopping) {
  Sawyer s;
  auto g = s.make();
  auto in = input(1.0, s.d.q_neutral, 0.1 * JointVector::Ones());
  in.command_received_s = 0.5;
  auto out = g.step(in);
  EXPECT_EQ(out.status, cr::GuardStatus::kNoCommand);
  EXPECT_EQ(out.qdot_rad_s, JointVector::Zero());
  EXPECT_FALSE(g.stopped());
}

TEST(CommandGuardConfig, ValidateNamesTheBadField) {
  cr::CommandGuardConfig c;
  c.velocity_scale = 1.5;
  {
    const std::string msg = clearbag::test::config_error([&] { c.validate(); });
    EXPECT_NE(msg.find("velocity_scale"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
}

TEST(CommandGuard, DefaultsToTheBringUpScaleOfTheLimits) {
  Sawyer s;
  auto g = s.make();
  EXPECT_EQ(g.config().velocity_scale, 0.3);
  JointVector qdot = JointVector::Zero();
  qdot[0] = s.d.velocity_limits()[0];
  const auto out = g.step(input(1.0, s.d.q_neutral, qdot));
  EXPECT_EQ(out.status, cr::GuardStatus::kClamped);
  EXPECT_NEAR(out.qdot_rad_s[0], 0.3 * s.d.velocity_limits()[0], 1e-12);
}

TEST(CommandGuard, TheRobotsOwnStopLatchesUntilReset) {
  Sawyer s;
  auto g = s.make();
  JointVector qdot = JointVector::Constant(0.05);
  auto in = input(1.0, s.d.q_neutral, qdot);
  in.robot_stopped = true;
  EXPECT_EQ(g.step(in).status, cr::GuardStatus::kStoppedRobotState);
  in = input(1.01, s.d.q_neutral, qdot);  // the robot is fine again: still latched
  const auto out = g.step(in);
  EXPECT_EQ(out.status, cr::GuardStatus::kStoppedRobotState);
  EXPECT_TRUE(out.qdot_rad_s.isZero(0.0));
  EXPECT_STREQ(cr::to_string(out.status), "stopped_robot_state");
  g.reset();
  EXPECT_EQ(g.step(input(1.02, s.d.q_neutral, qdot)).status, cr::GuardStatus::kOk);
}

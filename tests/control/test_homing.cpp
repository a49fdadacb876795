#include <gtest/gtest.h>

#include <random>

#include "clearbag/control/homing.hpp"
#include "clearbag/core/errors.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
const ArmModel& sawyer() {
  static const ArmModel m(sawyer_description());
  return m;
}
}  // namespace

TEST(HomingController, NeverExceedsTheSpeedRatioOfAnyJointAndReachesHome) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const JointVector sawyer_limit = sawyer().velocity_limit_rad_s;
  for (int trial = 0; trial < 20; ++trial) {
    ControllerConfig cc;
    cc.floor_z_m = -10.0;  // this test is about speeds
    HomingConfig hc;
    hc.gain_1_s = 5.0;  // every move of more than ~0.3 rad runs at the ratio
    HomingController h(sawyer(), sawyer().q_neutral, hc, cc);
    JointVector q = sawyer().q_neutral;
    for (int j = 0; j < kArmDof; ++j)
      q[j] = std::clamp(q[j] + 1.5 * u(rng), sawyer().lower_rad[j] + 0.05,
                        sawyer().upper_rad[j] - 0.05);
    // The effective limit: the controller's saturation, capped by Sawyer's (as PdController).
    const JointVector limit = cc.velocity_limit_rad_s.cwiseMin(sawyer_limit);
    double worst = 0.0, worst_of_sawyer = 0.0;
    int steps = 0;
    for (; steps < 20000 && !h.at_home(q); ++steps) {
      const JointVector qdot = h.step(q);
      ASSERT_TRUE(qdot.allFinite());
      worst = std::max(worst, (qdot.cwiseAbs().array() / limit.array()).maxCoeff());
      worst_of_sawyer =
          std::max(worst_of_sawyer, (qdot.cwiseAbs().array() / sawyer_limit.array()).maxCoeff());
      q += qdot * cc.period_s;
    }
    EXPECT_TRUE(h.at_home(q)) << "trial " << trial;
    EXPECT_LE(worst, 0.3 + 1e-12) << "trial " << trial;
    EXPECT_LE(worst_of_sawyer, 0.3 + 1e-12) << "trial " << trial;
    EXPECT_GT(worst, 0.29) << "trial " << trial << ": a large move should run at the ratio";
  }
}

TEST(HomingController, KeepsTheToolPointAboveTheFloor) {
  // A home below the floor: the move must stop at the floor instead of reaching it.
  JointVector q_home = sawyer().q_neutral;
  q_home[1] += 0.4;
  KinematicsWorkspace ws(sawyer());
  forward_kinematics(sawyer(), q_home, ws);
  const double z_home = ws.X_WE.translation().z();
  forward_kinematics(sawyer(), sawyer().q_neutral, ws);
  const double z_start = ws.X_WE.translation().z();
  ControllerConfig cc;
  cc.floor_z_m = 0.5 * (z_home + z_start);
  ASSERT_LT(z_home, cc.floor_z_m - 0.02);
  HomingController h(sawyer(), q_home, HomingConfig{}, cc);
  JointVector q = sawyer().q_neutral;
  double z_min = 1e9;
  for (int s = 0; s < 4000; ++s) {
    q += h.step(q) * cc.period_s;
    forward_kinematics(sawyer(), q, ws);
    z_min = std::min(z_min, ws.X_WE.translation().z());
  }
  EXPECT_GE(z_min, cc.floor_z_m - 1e-4);
  EXPECT_LT(z_min, cc.floor_z_m + 0.01) << "it never came near the floor";
}

TEST(HomingController, RejectsBadSettingsAndNonFiniteAngles) {
  HomingConfig c;
  c.speed_ratio = 1.5;
  EXPECT_THROW(HomingController(sawyer(), sawyer().q_neutral, c), ConfigError);
  HomingController h(sawyer(), sawyer().q_neutral);
  JointVector q = sawyer().q_neutral;
  q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(h.step(q).isZero(0.0));
}

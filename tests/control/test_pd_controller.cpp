#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/control/track.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
const ArmModel& sawyer() {
  static const ArmModel m(sawyer_description());
  return m;
}
PoseSample hold_at(const Eigen::Isometry3d& X) {
  PoseSample s;
  s.p_WE = X.translation();
  s.R_WE = X.linear();
  return s;
}
}  // namespace

TEST(OrientationError, IsSinAngleTimesAxisOfCurrentRelativeToDesiredInW) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Matrix3d R_d = so3_exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d d =
        0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * std::abs(n(rng));
    const Eigen::Matrix3d R = so3_exp(d) * R_d;  // current = desired turned by d in W
    const Eigen::Vector3d e_o = orientation_error(R, R_d);
    EXPECT_NEAR((e_o - std::sin(d.norm()) * d.normalized()).norm(), 0.0, 1e-12);
    // the paper's text (no 1/2) is twice ours; its code (-1/2 sum r_i x r_d,i) is ours
    Eigen::Vector3d text = Eigen::Vector3d::Zero(), code = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      text += R_d.col(i).cross(R.col(i));
      code += -0.5 * R.col(i).cross(R_d.col(i));
    }
    EXPECT_NEAR((text - 2.0 * e_o).norm(), 0.0, 1e-12);
    EXPECT_NEAR((code - e_o).norm(), 0.0, 1e-12);
  }
}

TEST(OrientationError, ChosenSignConvergesAndTheOppositeSignDiverges) {
  // pure rotation dynamics under w = -k e_o, integrated on SO(3)
  const Eigen::Matrix3d R_d = so3_exp(Eigen::Vector3d(0.1, -0.4, 1.0));
  for (double sign : {+1.0, -1.0}) {
    Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(0.3, 0.2, -0.1)) * R_d;
    const double h = 0.005;
    for (int k = 0; k < 4000; ++k) {
      const Eigen::Vector3d w = -0.8 * sign * orientation_error(R, R_d);
      R = so3_exp(h * w) * R;
    }
    const double angle = rotation_angle_between(R, R_d);
    if (sign > 0)
      EXPECT_LT(angle, 1e-5);
    else
      EXPECT_GT(angle, 3.0);  // driven to the far side
  }
}

TEST(ControllerConfig, ValidateNamesTheBadField) {
  ControllerConfig c;
  EXPECT_NO_THROW(c.validate());
  c.kp[3] = -1.0;
  {
    const std::string msg = clearbag::test::config_error([&] { c.validate(); });
    EXPECT_NE(msg.find("kp[3]"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
  c = ControllerConfig{};
  c.floor_z_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(c.validate(), ConfigError);
  c = ControllerConfig{};
  c.derivative_window = 0;
  EXPECT_THROW(PdController(sawyer(), c), ConfigError);
}

TEST(PdController, EffectiveLimitsAreTheSmallerOfOriginalAndSawyer) {
  PdController pd(sawyer());
  JointVector expect;
  expect << 1.74, 1.328, 1.957, 1.0, 1.0, 0.5, 0.5;
  EXPECT_NEAR((pd.velocity_limits() - expect).norm(), 0.0, 1e-12);
}

TEST(PdController, ZeroErrorAndZeroFeedForwardGiveZeroCommand) {
  PdController pd(sawyer());
  const JointVector q = sawyer().q_neutral;
  const ControlOutput out = pd.update(q, 0.0, hold_at(tool_pose(sawyer(), q)));
  EXPECT_EQ(out.status, ControlStatus::kOk);
  EXPECT_NEAR(out.qdot_rad_s.norm(), 0.0, 1e-12);
}

TEST(PdController, FeedForwardAloneReproducesTheDesiredTwist) {
  PdController pd(sawyer());
  const JointVector q = sawyer().q_neutral;
  PoseSample d = hold_at(tool_pose(sawyer(), q));
  d.v_WE << 0.02, -0.01, 0.015;
  d.w_WE << 0.0, 0.0, 0.1;
  const ControlOutput out = pd.update(q, 0.0, d);
  KinematicsWorkspace ws(sawyer());
  Jacobian67 J;
  forward_kinematics(sawyer(), q, ws);
  jacobian_WE(sawyer(), ws, J);
  EXPECT_NEAR((J * out.qdot_rad_s - d.twist()).norm(), 0.0, 1e-10);
}

TEST(PdController, RejectsNaNWithAZeroCommand) {
  PdController pd(sawyer());
  JointVector q = sawyer().q_neutral;
  PoseSample d = hold_at(tool_pose(sawyer(), q));
  d.p_WE.x() = std::numeric_limits<double>::quiet_NaN();
  ControlOutput out = pd.update(q, 0.0, d);
  EXPECT_EQ(out.status, ControlStatus::kNanRejected);
  EXPECT_EQ(out.qdot_rad_s, JointVector::Zero());
  q[2] = std::numeric_limits<double>::infinity();
  out = pd.update(q, 0.0, hold_at(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(out.status, ControlStatus::kNanRejected);
  EXPECT_TRUE(out.qdot_rad_s.allFinite());
}

TEST(PdController, SaturationScalesTheWholeVectorKeepingItsDirection) {
  ControllerConfig c;
  c.kd.setZero();
  PdController pd(sawyer(), c), free_pd(sawyer(), [] {
    ControllerConfig f;
    f.kd.setZero();
    f.velocity_limit_rad_s.setConstant(1e6);
    return f;
  }());
  const JointVector q = sawyer().q_neutral;
  PoseSample d = hold_at(tool_pose(sawyer(), q));
  d.p_WE += Eigen::Vector3d(0.5, -0.4, 0.3);  // a big jump: far beyond the limits
  const ControlOutput sat = pd.update(q, 0.0, d);
  const ControlOutput raw = free_pd.update(q, 0.0, d);
  EXPECT_EQ(sat.status, ControlStatus::kSaturated);
  EXPECT_NEAR(sat.speed_ratio, 1.0, 1e-12);
  EXPECT_NEAR(sat.qdot_rad_s.normalized().dot(raw.qdot_rad_s.normalized()), 1.0, 1e-12);
  EXPECT_TRUE(((sat.qdot_rad_s.cwiseAbs() - pd.velocity_limits()).array() <= 1e-12).all());
}

TEST(PdController, StopsAJointAtItsPositionLimit) {
  PdController pd(sawyer());
  JointVector q = sawyer().q_neutral;
  q[5] = sawyer().upper_rad[5] - 0.021;  // 1 mm rad inside the margin
  const Eigen::Isometry3d X = tool_pose(sawyer(), q);
  // ask for the rotation that a positive j5 step would produce
  JointVector q2 = q;
  q2[5] += 0.2;
  PoseSample d = hold_at(tool_pose(sawyer(), q2));
  (void)X;
  for (int k = 0; k < 200; ++k) {
    const ControlOutput out = pd.update(q, k * 0.005, d);
    q += 0.005 * out.qdot_rad_s;
    EXPECT_LE(q[5], sawyer().upper_rad[5] - 0.02 + 1e-12);
  }
  EXPECT_EQ(pd.update(q, 1.0, d).flags & status_bit(ControlStatus::kJointLimit),
            status_bit(ControlStatus::kJointLimit));
}

TEST(PdController, NeverDrivesTheToolBelowTheFloor) {
  ControllerConfig c;
  c.floor_z_m = -0.02;
  PdController pd(sawyer(), c);
  JointVector q = sawyer().q_neutral;
  PoseSample d = hold_at(tool_pose(sawyer(), q));
  d.p_WE.z() = -0.30;  // 30 cm into the table
  double z_min = 1.0;
  bool floor_flagged = false;
  for (int k = 0; k < 4000; ++k) {
    const ControlOutput out = pd.update(q, k * 0.005, d);
    floor_flagged |= (out.flags & status_bit(ControlStatus::kFloor)) != 0;
    q += 0.005 * out.qdot_rad_s;
    z_min = std::min(z_min, tool_pose(sawyer(), q).translation().z());
  }
  EXPECT_TRUE(floor_flagged);
  EXPECT_GE(z_min, -0.02 - 1e-6);
  EXPECT_LT(z_min, -0.019);  // it did go down to the floor
}

TEST(PdController, DampsNearASingularity) {
  // fully stretched arm: sigma_min(J) ~ 0
  PdController pd(sawyer());
  JointVector q = JointVector::Zero();
  PoseSample d = hold_at(tool_pose(sawyer(), q));
  d.p_WE.x() += 0.05;  // further out along the stretched arm
  const ControlOutput out = pd.update(q, 0.0, d);
  EXPECT_LT(out.sigma_min, pd.config().singular_value_threshold);
  EXPECT_TRUE(out.flags & status_bit(ControlStatus::kSlowingNearSingularity));
  EXPECT_TRUE(out.qdot_rad_s.allFinite());
}

TEST(DampedPseudoInverse, EqualsTheMoorePenroseInverseAwayFromSingularities) {
  KinematicsWorkspace ws(sawyer());
  Jacobian67 J;
  forward_kinematics(sawyer(), sawyer().q_neutral, ws);
  jacobian_WE(sawyer(), ws, J);
  Vector6d V;
  V << 0.1, -0.2, 0.05, 0.3, 0.0, -0.1;
  JointVector qdot;
  double s = 0.0;
  EXPECT_EQ(damped_pseudo_inverse_solve(J, V, 0.04, 0.04, qdot, s), 0.0);
  const Eigen::Matrix<double, 7, 6> pinv = J.completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_NEAR((qdot - pinv * V).norm(), 0.0, 1e-10);
}

// closed loop from the neutral pose to grasp poses over the paper's workspace
TEST(PdControllerClosedLoop, ReachesGraspPosesOverThePaperWorkspace) {
  std::mt19937 rng(2023);
  std::uniform_real_distribution<double> dxy(-0.10, 0.10), dth(0.0, kPi);
  std::uniform_real_distribution<double> dz(0.0, 0.10);
  const Eigen::Vector3d c(0.545, 0.086, -0.015);
  for (int k = 0; k < 12; ++k) {
    TrackRequest req;
    req.goal.p_WG = c + Eigen::Vector3d(dxy(rng), dxy(rng), k % 2 ? 0.0 : dz(rng));
    req.goal.theta_rad = dth(rng);
    req.duration_s = 5.0;
    const TrackResult r = track_goal(sawyer(), sawyer().q_neutral, req);
    EXPECT_TRUE(r.reached) << r.failure;
    EXPECT_LT(r.final_position_error_m, 1e-3);
    EXPECT_LT(r.final_angle_error_rad, 0.01);
    EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
    EXPECT_FALSE(r.any_limit_exceeded);
    EXPECT_FALSE(r.any_non_finite_command);
    EXPECT_EQ(r.status_counts[static_cast<int>(ControlStatus::kNanRejected)], 0);
  }
}

TEST(PdControllerClosedLoop, ConvergesWithDelayAndNoise) {
  TrackRequest req;
  req.goal.p_WG << 0.6, 0.0, -0.015;
  req.goal.theta_rad = 2.8;
  req.robot.delay_cycles = 3;
  req.robot.velocity_noise_rad_s = 0.002;
  req.robot.seed = 42;
  const TrackResult r = track_goal(sawyer(), sawyer().q_neutral, req);
  EXPECT_TRUE(r.reached) << r.failure;
  EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
}

TEST(PdControllerClosedLoop, UnreachableGoalFailsWithAReason) {
  TrackRequest req;
  req.goal.p_WG << 3.0, 0.0, 0.2;
  TrackResult r = track_goal(sawyer(), sawyer().q_neutral, req);
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.failure.find("unreachable"), std::string::npos) << r.failure;
  // inside the loose reach bound but outside the real workspace: runs, then says so
  req.goal.p_WG << 1.15, 0.6, 0.5;
  req.duration_s = 3.0;
  req.settle_s = 2.0;
  r = track_goal(sawyer(), sawyer().q_neutral, req);
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.failure.find("not reached"), std::string::npos) << r.failure;
  EXPECT_FALSE(r.any_non_finite_command);
  EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
}

TEST(TrackRequest, NaNGoalIsBadInput) {
  TrackRequest req;
  req.goal.p_WG.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(track_goal(sawyer(), sawyer().q_neutral, req), InputError);
}

TEST(ToolFrames, PaperRfIsOurYawWithTheOppositeSense) {
  for (double th : {0.0, 0.3, 1.2, 2.9}) {
    EXPECT_NEAR((paper_R_f(th) - R_WG_from_yaw(kPi - th)).norm(), 0.0, 1e-12);
  }
  // the Sawyer's neutral pose is a top-down grasp at yaw pi/2, E 8 cm above the grasp plane
  const Eigen::Isometry3d X0 = tool_pose(sawyer(), sawyer().q_neutral);
  const Eigen::Matrix3d R0 = X0.linear();
  EXPECT_LT(rotation_angle_between(R0, R_WG_from_yaw(kPi / 2)), 1e-3);
  EXPECT_NEAR((X0.translation() - Eigen::Vector3d(0.450, 0.160, 0.066)).norm(), 0.0, 1e-3);
  // the closest representative keeps the turn within a quarter turn
  for (double th : {0.0, 0.5, 1.6, 3.0})
    EXPECT_LE(rotation_angle_between(R0, top_down_rotation_closest_to(th, R0)), kPi / 2 + 1e-3);
}

TEST(ToolFrames, WristRangeChoiceAvoidsTheEndOfJ6) {
  // from the neutral pose, turn the wrist by -1.2 rad (a top-down pose with j6 near its top end)
  const ArmModel& m = sawyer();
  JointVector q = m.q_neutral;
  q[6] = 4.5;
  const Eigen::Matrix3d R = tool_pose(m, q).linear();
  for (double th : {0.0, 0.4, 0.9, 1.5, 2.2, 3.0}) {
    const Eigen::Matrix3d Rg =
        top_down_rotation_within_wrist_range(th, R, q[6], m.lower_rad[6], m.upper_rad[6]);
    const double dq6 = so3_log(R.transpose() * Rg).z();
    EXPECT_LE(q[6] + dq6, q[6] + 1e-9) << th;  // never further toward the end it is near
    // it is one of the two equivalent grasps
    EXPECT_LT(std::min(rotation_angle_between(Rg, R_WG_from_yaw(th)),
                       rotation_angle_between(Rg, R_WG_from_yaw(th + kPi))),
              1e-12);
  }
}

TEST(ToolFrames, CarryChoiceLeavesAtMostAQuarterTurnForTheCarry) {
  // From the neutral pose (j6 at 3.32 rad, 1.4 rad below its end) to a grasp at any yaw and on to
  // the lift's yaw 0: the carried turn, measured by the plain wrist-range rule from the chosen
  // grasp, is at most a quarter turn; the grasp is one of the two equivalent ones and its
  // predicted j6 stays in range. The nearest-half-turn rule carries up to 2.28 rad at yaw 0.86.
  const ArmModel& m = sawyer();
  const JointVector q = m.q_neutral;
  const Eigen::Matrix3d R0 = tool_pose(m, q).linear();
  const auto carried = [&](const Eigen::Matrix3d& Rg) {
    const double q6 = q[6] + so3_log(R0.transpose() * Rg).z();
    EXPECT_GE(q6, m.lower_rad[6] + 0.3 - 1e-9);
    EXPECT_LE(q6, m.upper_rad[6] - 0.3 + 1e-9);
    return rotation_angle_between(
        Rg, top_down_rotation_within_wrist_range(0.0, Rg, q6, m.lower_rad[6], m.upper_rad[6]));
  };
  for (double th = -kPi; th <= kPi; th += 0.05) {
    const Eigen::Matrix3d Rg =
        top_down_rotation_for_carry(th, 0.0, R0, q[6], m.lower_rad[6], m.upper_rad[6]);
    EXPECT_LT(std::min(rotation_angle_between(Rg, R_WG_from_yaw(th)),
                       rotation_angle_between(Rg, R_WG_from_yaw(th + kPi))),
              1e-12)
        << th;
    EXPECT_LE(carried(Rg), kPi / 2 + 1e-3) << th;
  }
  EXPECT_GT(
      carried(top_down_rotation_within_wrist_range(0.86, R0, q[6], m.lower_rad[6], m.upper_rad[6])),
      2.2);
}

#include "clearbag/control/control_config.hpp"

TEST(ControlConfig, DefaultsAreValidAndEachPartIsChecked) {
  ControlConfig c;
  EXPECT_NO_THROW(c.validate());
  c.executor.controller.kd[0] = std::numeric_limits<double>::quiet_NaN();
  {
    const std::string msg = clearbag::test::config_error([&] { c.validate(); });
    EXPECT_NE(msg.find("ControllerConfig.kd[0]"), std::string::npos)
        << "no ConfigError naming it: " << msg;
  }
  c = ControlConfig{};
  c.denoiser.early_share = 1.5;
  EXPECT_THROW(c.validate(), ConfigError);
  c = ControlConfig{};
  c.kinematic_robot.delay_cycles = -1;
  EXPECT_THROW(c.validate(), ConfigError);
  // the paper's defaults
  EXPECT_DOUBLE_EQ(c.executor.controller.kp[0], 0.8);
  EXPECT_DOUBLE_EQ(c.executor.controller.kd[5], 0.4);
  EXPECT_DOUBLE_EQ(c.denoiser.window_s, 10.0);
  EXPECT_DOUBLE_EQ(c.denoiser.neighbour_radius_m, 0.01);
}

TEST(PdControllerClosedLoop, AngularFeedForwardKeepsTheRotationOnTheTrajectory) {
  // the original code zeroed the angular feed-forward: the rotation then lags its trajectory
  TrackRequest req;
  req.goal.p_WG << 0.545, 0.086, -0.015;
  req.goal.theta_rad = 0.3;  // a turn of about 1.27 rad from the neutral yaw pi/2
  req.settle_s = 10.0;
  const TrackResult with = track_goal(sawyer(), sawyer().q_neutral, req);
  req.controller.angular_feedforward = false;
  const TrackResult without = track_goal(sawyer(), sawyer().q_neutral, req);
  EXPECT_LT(with.max_tracking_angle_error_rad, 0.005);
  EXPECT_GT(without.max_tracking_angle_error_rad, 0.1);
  EXPECT_TRUE(with.reached);
}

TEST(PdController, CommandIsFiniteAndWithinLimitsForArbitraryInputs) {
  // random joint angles (also outside the limits), random desired poses and twists up to absurd
  // magnitudes, non-orthonormal "rotations", occasional NaN/inf: the command stays safe
  PdController pd(sawyer());
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0), expo(-3.0, 300.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  int rejected = 0;
  for (int k = 0; k < 20000; ++k) {
    JointVector q;
    for (int i = 0; i < kArmDof; ++i) q[i] = 5.0 * u(rng);
    PoseSample d;
    const double scale = std::pow(10.0, expo(rng) * (k % 3 == 0 ? 1.0 : 0.01));
    d.p_WE = scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
    d.R_WE = k % 5 == 0 ? Eigen::Matrix3d::Random()
                        : so3_exp(3.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    d.v_WE = scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
    d.w_WE = scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (k % 97 == 0) d.p_WE.y() = nan;
    if (k % 89 == 0) d.w_WE.x() = inf;
    if (k % 83 == 0) q[4] = nan;
    const ControlOutput out = pd.update(q, 0.005 * k, d);
    ASSERT_TRUE(out.qdot_rad_s.allFinite()) << "k " << k;
    ASSERT_TRUE(((out.qdot_rad_s.cwiseAbs() - pd.velocity_limits()).array() <= 1e-12).all())
        << "k " << k;
    rejected += out.status == ControlStatus::kNanRejected;
  }
  EXPECT_GT(rejected, 500);  // the NaN/inf cases and the overflowing ones were caught
}

#include <gtest/gtest.h>

#include <random>

#include "clearbag/control/so3.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/grasp.hpp"

using namespace clearbag;
using namespace clearbag::control;

TEST(CubicTrajectory, PaperSystemAgreesWithClosedForm) {
  const double t_i = 2.0, T = 10.0, x_i = 0.3, x_f = -0.45;
  const Eigen::Vector4d c = cubic_coefficients_paper(t_i, t_i + T, x_i, x_f);
  CubicPositionTrajectory traj({x_i, 0, 0}, {x_f, 0, 0}, t_i, T);
  for (double t = t_i; t <= t_i + T; t += 0.37) {
    const double x = c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t;
    const double xd = c[1] + 2 * c[2] * t + 3 * c[3] * t * t;
    const PositionSample s = traj.sample(t);
    EXPECT_NEAR(s.p_W.x(), x, 1e-10);
    EXPECT_NEAR(s.v_W.x(), xd, 1e-10);
  }
}

TEST(CubicTrajectory, EndsAtGoalWithZeroVelocity) {
  const Eigen::Vector3d a(0.5, -0.2, 0.4), b(0.6, 0.2, -0.015);
  CubicPositionTrajectory traj(a, b, 1.0, 4.0);
  EXPECT_NEAR((traj.sample(1.0).p_W - a).norm(), 0.0, 1e-15);
  EXPECT_NEAR(traj.sample(1.0).v_W.norm(), 0.0, 1e-15);
  EXPECT_NEAR((traj.sample(5.0).p_W - b).norm(), 0.0, 1e-15);
  EXPECT_NEAR(traj.sample(5.0).v_W.norm(), 0.0, 1e-15);
  // holds outside the interval
  EXPECT_NEAR((traj.sample(-3.0).p_W - a).norm(), 0.0, 1e-15);
  EXPECT_NEAR((traj.sample(99.0).p_W - b).norm(), 0.0, 1e-15);
  EXPECT_EQ(traj.sample(99.0).v_W.norm(), 0.0);
  // the peak speed of the cubic is 1.5 |b - a| / T, at mid time
  EXPECT_NEAR(traj.sample(3.0).v_W.norm(), 1.5 * (b - a).norm() / 4.0, 1e-12);
}

TEST(CubicTrajectory, VelocityIsDerivativeOfPosition) {
  CubicPositionTrajectory traj({0, 0, 0}, {0.1, -0.3, 0.2}, 0.0, 3.0);
  const double h = 1e-6;
  for (double t = 0.1; t < 3.0; t += 0.25) {
    const Eigen::Vector3d fd = (traj.sample(t + h).p_W - traj.sample(t - h).p_W) / (2 * h);
    EXPECT_NEAR((fd - traj.sample(t).v_W).norm(), 0.0, 1e-8);
    const Eigen::Vector3d fa = (traj.sample(t + h).v_W - traj.sample(t - h).v_W) / (2 * h);
    EXPECT_NEAR((fa - traj.sample(t).a_W).norm(), 0.0, 1e-6);
  }
}

TEST(CubicTrajectory, ZeroDurationJumpsToGoal) {
  CubicPositionTrajectory traj({0, 0, 0}, {1, 2, 3}, 1.0, 0.0);
  EXPECT_EQ(traj.sample(0.5).p_W, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(traj.sample(1.0).p_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(traj.sample(1.0).v_W.allFinite());
}

namespace {
// world angular velocity from central differences of R_d(t): Rdot R^T = hat(omega)
Eigen::Vector3d omega_fd(const RotationTrajectory& traj, double t) {
  const double h = 1e-6;
  return so3_log(traj.sample(t + h).R_W * traj.sample(t - h).R_W.transpose()) / (2 * h);
}
}  // namespace

TEST(RotationTrajectory, EndsAtGoalWithZeroAngularVelocity) {
  const Eigen::Matrix3d R_e = so3_exp(Eigen::Vector3d(0.2, -2.9, 0.1));
  const Eigen::Matrix3d R_f = R_WG_from_yaw(2.5);
  RotationTrajectory traj(R_e, R_f, 0.0, 10.0);
  EXPECT_NEAR((traj.sample(0.0).R_W - R_e).norm(), 0.0, 1e-14);
  EXPECT_NEAR((traj.sample(10.0).R_W - R_f).norm(), 0.0, 1e-14);
  EXPECT_NEAR(traj.sample(0.0).w_W.norm(), 0.0, 1e-15);
  EXPECT_NEAR(traj.sample(10.0).w_W.norm(), 0.0, 1e-15);
}

TEST(RotationTrajectory, AngularVelocityInWMatchesFiniteDifferences) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix3d R_e = so3_exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Matrix3d R_f = so3_exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    RotationTrajectory traj(R_e, R_f, 1.0, 5.0);
    for (double t = 1.2; t < 5.9; t += 0.6) {
      const RotationSample s = traj.sample(t);
      EXPECT_NEAR((omega_fd(traj, t) - s.w_W).norm(), 0.0, 1e-7);
      // for w(t) along a fixed axis, omega_W = R_e wdot
      const double h = 1e-6;
      const Eigen::Vector3d wdot =
          (traj.sample(t + h).w_body - traj.sample(t - h).w_body) / (2 * h);
      EXPECT_NEAR((R_e * wdot - s.w_W).norm(), 0.0, 1e-7);
    }
  }
}

TEST(RotationTrajectory, HandlesAHalfTurn) {
  // R_c = diag(-1, 1, -1) to the grasp frame at yaw 0, a half turn about z
  const Eigen::Matrix3d R_c = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  RotationTrajectory traj(R_c, R_WG_from_yaw(0.0), 0.0, 2.0);
  EXPECT_NEAR(traj.total_rotation().norm(), kPi, 1e-12);
  EXPECT_NEAR((traj.sample(2.0).R_W - R_WG_from_yaw(0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((omega_fd(traj, 0.7) - traj.sample(0.7).w_W).norm(), 0.0, 1e-7);
}

TEST(PoseTrajectory, CombinesPositionAndRotationOverOneInterval) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.translation() << 0.6, 0.1, 0.3;
  a.linear() = R_WG_from_yaw(0.3);
  b.translation() << 0.5, 0.0, -0.015;
  b.linear() = R_WG_from_yaw(1.4);
  PoseTrajectory traj(a, b, 0.5, 3.0);
  EXPECT_DOUBLE_EQ(traj.t_end_s(), 3.5);
  const PoseSample s = traj.sample(3.5);
  EXPECT_NEAR((s.p_WE - b.translation()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.R_WE - b.linear()).norm(), 0.0, 1e-14);
  EXPECT_NEAR(s.twist().norm(), 0.0, 1e-15);
  // mid-way the rotation is about the vertical (both ends are top-down grasps)
  const PoseSample m = traj.sample(2.0);
  EXPECT_NEAR(m.w_WE.head<2>().norm(), 0.0, 1e-12);
  EXPECT_GT(std::abs(m.w_WE.z()), 0.1);
}

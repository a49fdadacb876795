#include <gtest/gtest.h>

#include <random>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/so3.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
JointVector random_q(const ArmModel& m, std::mt19937& rng) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    std::uniform_real_distribution<double> u(m.lower_rad[i], m.upper_rad[i]);
    q[i] = u(rng);
  }
  return q;
}
}  // namespace

TEST(ArmKinematics, ModelHasSevenJointsAndTheSawyerLimits) {
  const ArmModel m(sawyer_description());
  EXPECT_EQ(m.links.size(), 9u);
  EXPECT_EQ(m.links.back().name, "right_hand");
  EXPECT_DOUBLE_EQ(m.upper_rad[1], 2.2736);
  EXPECT_DOUBLE_EQ(m.velocity_limit_rad_s[6], 4.545);
  EXPECT_GT(m.max_reach_m, 1.2);
}

TEST(ArmKinematics, ForwardKinematicsMatchesChainingTheDescription) {
  // second method: chain LinkDescription::transform(q) straight from the description
  const RobotDescription d = sawyer_description(0.15);
  const ArmModel m(d);
  KinematicsWorkspace ws(m);
  std::mt19937 rng(1);
  for (int k = 0; k < 50; ++k) {
    const JointVector q = random_q(m, rng);
    forward_kinematics(m, q, ws);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    int j = 0;
    for (size_t i = 0; i < d.chain.size(); ++i) {
      X = X * d.chain[i].transform(d.chain[i].revolute ? q[j++] : 0.0);
      EXPECT_NEAR((ws.X_W_link[i].matrix() - X.matrix()).norm(), 0.0, 1e-12)
          << d.chain[i].link_name;
    }
    const Eigen::Isometry3d X_WE = X * d.X_HE;
    EXPECT_NEAR((ws.X_WE.matrix() - X_WE.matrix()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((tool_pose(m, q).matrix() - X_WE.matrix()).norm(), 0.0, 1e-12);
  }
}

TEST(ArmKinematics, ToolPointIsToolLengthAlongFlangeZ) {
  const ArmModel m(sawyer_description(0.2));
  KinematicsWorkspace ws(m);
  forward_kinematics(m, m.q_neutral, ws);
  const Eigen::Vector3d d = ws.X_WE.translation() - ws.X_WH.translation();
  EXPECT_NEAR((d - 0.2 * ws.X_WH.linear().col(2)).norm(), 0.0, 1e-14);
}

TEST(ArmKinematics, ZeroPoseIsStretchedOutHorizontally) {
  // sawyer.md: with all joints at zero the arm is stretched out horizontally
  const ArmModel m(sawyer_description(0.0));
  const Eigen::Isometry3d X = tool_pose(m, JointVector::Zero());
  const Eigen::Vector3d p = X.translation() - m.p_W_shoulder;
  EXPECT_GT(p.head<2>().norm(), 0.9);
  EXPECT_LT(std::abs(X.translation().z() - 0.317), 0.05);
}

TEST(ArmKinematics, JacobianMatchesFiniteDifferencesOnRandomConfigurations) {
  const ArmModel m(sawyer_description());
  KinematicsWorkspace ws(m), wp(m), wm(m);
  Jacobian67 J;
  std::mt19937 rng(2);
  const double h = 1e-6;
  for (int k = 0; k < 100; ++k) {
    const JointVector q = random_q(m, rng);
    forward_kinematics(m, q, ws);
    jacobian_WE(m, ws, J);
    for (int i = 0; i < kArmDof; ++i) {
      JointVector dq = JointVector::Zero();
      dq[i] = h;
      forward_kinematics(m, q + dq, wp);
      forward_kinematics(m, q - dq, wm);
      const Eigen::Vector3d v = (wp.X_WE.translation() - wm.X_WE.translation()) / (2 * h);
      const Eigen::Vector3d w = so3_log(wp.X_WE.linear() * wm.X_WE.linear().transpose()) / (2 * h);
      EXPECT_NEAR((v - J.block<3, 1>(0, i)).norm(), 0.0, 1e-8) << "k " << k << " joint " << i;
      EXPECT_NEAR((w - J.block<3, 1>(3, i)).norm(), 0.0, 1e-8) << "k " << k << " joint " << i;
    }
  }
}

TEST(ArmKinematics, JacobianTimesQdotIsTheToolTwist) {
  // identity check along a random direction: J qdot against the motion over a small step
  const ArmModel m(sawyer_description());
  KinematicsWorkspace a(m), b(m);
  Jacobian67 J;
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const JointVector q = random_q(m, rng);
  JointVector qdot;
  for (int i = 0; i < kArmDof; ++i) qdot[i] = n(rng);
  const double h = 1e-7;
  forward_kinematics(m, q - h * qdot, a);
  forward_kinematics(m, q + h * qdot, b);
  forward_kinematics(m, q, a);  // a now at q
  jacobian_WE(m, a, J);
  const Vector6d V = J * qdot;
  KinematicsWorkspace c(m);
  forward_kinematics(m, q - h * qdot, c);
  EXPECT_NEAR(((b.X_WE.translation() - c.X_WE.translation()) / (2 * h) - V.head<3>()).norm(), 0.0,
              1e-6);
}

TEST(ArmKinematics, RejectsADescriptionWithoutSevenJoints) {
  RobotDescription d = sawyer_description();
  d.chain.pop_back();
  d.chain.erase(d.chain.begin() + 3);
  EXPECT_THROW(ArmModel{d}, ConfigError);
}

// De-noiser -> executor -> kinematic robot: the control module's whole path, offline.
#include <gtest/gtest.h>

#include <random>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/so3.hpp"
#include "clearbag/core/angles.hpp"

using namespace clearbag;
using namespace clearbag::control;

TEST(ControlPipeline, NoisyProposalsBecomeOneGraspThatIsExecuted) {
  const ArmModel model(sawyer_description());
  // a planner at 20 Hz: 60 % near the true grasp (2 mm noise, theta near 175 deg, across the wrap),
  // 25 % at a competing grasp, 15 % scattered
  const Eigen::Vector3d truth(0.57, 0.05, -0.015), other(0.50, 0.14, -0.015);
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 0.002), dth(0.0, deg_to_rad(3.0));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Denoiser d;
  std::optional<DenoiseDecision> decision;
  for (int k = 0; k < 400 && !decision; ++k) {
    GraspPose g;
    const double r = u(rng);
    if (r < 0.6) {
      g.p_WG = truth + Eigen::Vector3d(n(rng), n(rng), 0.0);
      g.theta_rad = wrap_half_turn(deg_to_rad(175.0) + dth(rng));
    } else if (r < 0.85) {
      g.p_WG = other + Eigen::Vector3d(n(rng), n(rng), 0.0);
      g.theta_rad = deg_to_rad(60.0);
    } else {
      g.p_WG = Eigen::Vector3d(0.45 + 0.2 * u(rng), -0.02 + 0.2 * u(rng), -0.015);
      g.theta_rad = kPi * u(rng);
    }
    if (d.add(g, 0.05 * k).decided_now) decision = d.decision();
  }
  ASSERT_TRUE(decision);
  EXPECT_TRUE(decision->early);
  EXPECT_LT(decision->decision_time_s, 10.0);
  const GraspPose grasp = decision->cluster.pose;
  EXPECT_LT((grasp.p_WG - truth).norm(), 0.0015);
  EXPECT_LT(undirected_angle_distance(grasp.theta_rad, deg_to_rad(175.0)), deg_to_rad(2.0));

  KinematicRobotConfig rc;
  rc.object_width_m = 0.003;
  KinematicRobot robot(model, model.q_neutral, rc);
  GraspExecutor ex(model);
  ex.set_control_period(robot.control_period_s());
  ex.start(grasp, 0.0);
  Eigen::Isometry3d X_at_close = Eigen::Isometry3d::Identity();
  while (!ex.finished()) {
    const JointState s = robot.read_state();
    const ExecutorCommand c = ex.update(s, s.stamp_s);
    if (c.phase == ExecutorPhase::kClose) X_at_close = tool_pose(model, s.q_rad);
    robot.command_joint_velocity(c.qdot_rad_s);
    robot.command_gripper(c.gripper);
    ASSERT_TRUE(robot.wait_for_next_cycle());
    ASSERT_LT(s.stamp_s, 120.0);
  }
  EXPECT_EQ(ex.phase(), ExecutorPhase::kDone) << ex.abort_reason();
  // the fingers closed where the de-noiser said, across the grasp line
  EXPECT_LT((X_at_close.translation() - grasp.p_WG).norm(), 0.002);
  const double yaw_err =
      std::min(rotation_angle_between(X_at_close.linear(), R_WG_from_yaw(grasp.theta_rad)),
               rotation_angle_between(X_at_close.linear(), R_WG_from_yaw(grasp.theta_rad + kPi)));
  EXPECT_LT(yaw_err, 0.02);
}

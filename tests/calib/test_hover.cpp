// The hover check on the kinematic robot: the fingertips end 5 cm above the table point that a
// pixel shows, moving slowly.
#include <gtest/gtest.h>

#include "clearbag/calib/tool_moves.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/core/robot_description.hpp"

namespace cc = clearbag::calib;
namespace ctl = clearbag::control;

TEST(HoverCheck, FingertipsEndFiveCentimetresAboveThePixelsTablePoint) {
  const ctl::ArmModel arm(clearbag::sawyer_description());
  // A tilted camera rolled about its axis, 0.5 m from the table at z = -0.015.
  const Eigen::Vector3d c(0.55, 0.10, -0.015);
  Eigen::Isometry3d X_WC = clearbag::look_at(c + Eigen::Vector3d(0.0, -0.25, 0.45), c);
  X_WC.linear() =
      X_WC.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const clearbag::PinholeCameraModel cam(
      {900, 900, 639.5, 359.5, 1280, 720, {0.05, -0.02, 0, 0, 0}}, X_WC, c.z());
  for (const Eigen::Vector2d uv :
       {Eigen::Vector2d(640, 360), Eigen::Vector2d(300, 500), Eigen::Vector2d(1000, 200)}) {
    ctl::KinematicRobot robot(arm, arm.q_neutral);
    const auto goal =
        cc::hover_pose(cam, uv, c.z(), 0.05, ctl::tool_pose(arm, arm.q_neutral).linear());
    ASSERT_TRUE(goal);
    const cc::ToolMoveResult r = cc::move_tool_to(robot, arm, *goal, {});
    ASSERT_TRUE(r.reached) << r.failure;
    // Where the fingertips are, by the kinematics of the true joint angles ...
    const Eigen::Vector3d p_WE = ctl::tool_pose(arm, robot.q_true()).translation();
    // ... is 5 cm above the table point that the pixel shows (independently: back through the
    // camera).
    const Eigen::Vector3d p_table = p_WE - Eigen::Vector3d(0, 0, 0.05);
    EXPECT_NEAR(p_table.z(), c.z(), 1e-3);
    EXPECT_LT((*cam.world_to_pixel(p_table) - uv).norm(), 1.5) << uv.transpose();
    EXPECT_LE(r.max_joint_speed_ratio, 0.3 + 1e-9);
    // The fingertips point down.
    EXPECT_LT(
        (ctl::tool_pose(arm, robot.q_true()).linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(),
        0.02);
  }
}

TEST(HoverCheck, APixelWhoseRayMissesTheTableGivesNoTarget) {
  // Camera looking horizontally along +x_W with image u along +y_W, so v runs up (+z_W): the
  // bottom rows' rays point up and never meet the table below.
  const Eigen::Isometry3d X_WC =
      clearbag::look_at({0.5, 0, 0.3}, {2.0, 0, 0.3}, Eigen::Vector3d::UnitY());
  const clearbag::PinholeCameraModel cam({900, 900, 639.5, 359.5, 1280, 720, {}}, X_WC, 0.0);
  EXPECT_FALSE(cc::hover_pose(cam, {640, 710}, 0.0, 0.05, Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(cc::hover_pose(cam, {640, 10}, 0.0, 0.05, Eigen::Matrix3d::Identity()));
}

TEST(HoverCheck, AGoalBelowTheWorkspaceFloorIsRefusedWithoutMoving) {
  const ctl::ArmModel arm(clearbag::sawyer_description());
  ctl::KinematicRobot robot(arm, arm.q_neutral);
  Eigen::Isometry3d goal = ctl::tool_pose(arm, arm.q_neutral);
  goal.translation().z() = -0.5;
  const cc::ToolMoveResult r = cc::move_tool_to(robot, arm, goal, {});
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.failure.find("floor"), std::string::npos);
  EXPECT_EQ(robot.q_true(), arm.q_neutral);
}

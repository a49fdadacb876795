// The calibration pose list and the check that runs before the arm moves.
#include <gtest/gtest.h>

#include <fstream>

#include "clearbag/calib/calibration_poses.hpp"
#include "clearbag/core/robot_description.hpp"
#include "common/test_util.hpp"

namespace cc = clearbag::calib;
using clearbag::JointVector;

namespace {
const clearbag::RobotDescription kSawyer = clearbag::sawyer_description();
const clearbag::control::ArmModel kArm(kSawyer);
const clearbag::control::RobotCell kCell;
}  // namespace

TEST(CalibrationPoses, PosesNearNeutralPassTheCheck) {
  std::vector<JointVector> poses(2, kSawyer.q_neutral);
  poses[0][0] += 0.2;
  poses[1][5] -= 0.2;
  EXPECT_EQ(cc::check_calibration_path(kArm, kCell, kSawyer.q_neutral, poses), std::nullopt);
}

TEST(CalibrationPoses, APoseOutsideTheWorkspaceBoxIsRefusedByNumber) {
  std::vector<JointVector> poses(3, kSawyer.q_neutral);
  poses[1][0] += 2.2;  // behind the robot
  ASSERT_FALSE(
      kCell.workspace.contains(clearbag::control::tool_pose(kArm, poses[1]).translation()));
  const auto why = cc::check_calibration_path(kArm, kCell, std::nullopt, poses);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("pose 2 of 3"), std::string::npos) << *why;
  EXPECT_NE(why->find("outside the workspace box"), std::string::npos) << *why;
}

TEST(CalibrationPoses, AJointPastItsLimitLessTheMarginIsRefused) {
  std::vector<JointVector> poses(1, kSawyer.q_neutral);
  poses[0][3] = kArm.upper_rad[3] - 0.01;  // inside the limit, inside the 0.02 rad margin
  const auto why = cc::check_calibration_path(kArm, kCell, std::nullopt, poses);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("right_j3"), std::string::npos) << *why;
}

TEST(CalibrationPoses, AMoveThatLeavesTheBoxBetweenTwoGoodPosesIsRefused) {
  // Both ends point sideways; the straight joint-space line between them swings j0 through the
  // front, past the box's x limit: the path is sampled, not only its ends.
  using clearbag::control::tool_pose;
  std::vector<JointVector> poses(2, kSawyer.q_neutral);
  poses[0][0] = -1.6;
  poses[1][0] = 1.6;
  JointVector mid = kSawyer.q_neutral;
  mid[0] = 0.0;
  clearbag::control::RobotCell cell;
  cell.workspace.min_W = {-1.5, -1.5, -0.25};
  cell.workspace.max_W = {std::max(tool_pose(kArm, poses[0]).translation().x(),
                                   tool_pose(kArm, poses[1]).translation().x()) +
                              0.05,
                          1.5, 1.5};
  ASSERT_GT(tool_pose(kArm, mid).translation().x(), cell.workspace.max_W.x());
  EXPECT_EQ(cc::check_calibration_path(kArm, cell, std::nullopt, {poses[0]}), std::nullopt);
  EXPECT_EQ(cc::check_calibration_path(kArm, cell, std::nullopt, {poses[1]}), std::nullopt);
  const auto why = cc::check_calibration_path(kArm, cell, std::nullopt, poses);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("the move from pose 1 to pose 2 of 2"), std::string::npos) << *why;
  // The same from the arm's joint angles: the first segment is checked too.
  const auto from_arm = cc::check_calibration_path(kArm, cell, poses[0], {poses[1]});
  ASSERT_TRUE(from_arm);
  EXPECT_NE(from_arm->find("the move from the arm's joint angles to pose 1"), std::string::npos)
      << *from_arm;
}

TEST(CalibrationPoses, TheFileIsReadAndABadPoseIsNamed) {
  const auto dir = clearbag::test::temp_dir("calib_poses");
  std::ofstream(dir / "good.json")
      << R"({"poses": [{"q_rad": [0, -1.18, 0, 2.18, 0, 0.57, 3.3]}]})";
  const auto poses = cc::read_calibration_poses((dir / "good.json").string());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0][3], 2.18);
  std::ofstream(dir / "short.json") << R"({"poses": [{"q_rad": [0, 1]}, {"q_rad": [1]}]})";
  const std::string e = clearbag::test::input_error(
      [&] { cc::read_calibration_poses((dir / "short.json").string()); });
  EXPECT_NE(e.find("pose 1"), std::string::npos) << e;
  EXPECT_NE(e.find("short.json"), std::string::npos) << e;
  std::ofstream(dir / "empty.json") << R"({"poses": []})";
  EXPECT_NE(clearbag::test::input_error([&] {
              cc::read_calibration_poses((dir / "empty.json").string());
            }).find("empty"),
            std::string::npos);
}

// The calibration views behaviour alone (no ROS): on the kinematic robot with a sink that keeps
// the views in memory.
#include <gtest/gtest.h>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/calibration_views.hpp"

namespace cr = clearbag::ros;
namespace ctl = clearbag::control;
using clearbag::JointVector;

namespace {
const clearbag::RobotDescription kSawyer = clearbag::sawyer_description();

// Records every view at once (or fails them all), noting when it was asked.
struct MemorySink final : cr::ViewSink {
  bool fail = false;
  int restarts = 0;
  std::vector<JointVector> q;
  std::vector<double> t_s;
  Status record(std::size_t, const clearbag::JointState& s, const Eigen::Isometry3d&,
                std::string& why) override {
    if (fail) {
      why = "no camera";
      return Status::kFailed;
    }
    q.push_back(s.q_rad);
    t_s.push_back(s.stamp_s);
    return Status::kRecorded;
  }
  void restart() override {
    ++restarts;
    q.clear();
    t_s.clear();
  }
};

cr::CalibrationViewsConfig config() {
  cr::CalibrationViewsConfig c;
  c.pose_file = "unused";
  c.speed_ratio = 0.3;
  c.gain_1_s = 3.0;
  c.settle_s = 0.5;
  return c;
}

// Runs the behaviour until it finishes (or 60 s of simulated time); returns the time of the last
// non-zero command before each recorded view.
struct RunLog {
  std::vector<double> last_motion_before_view_s;
  JointVector max_qdot = JointVector::Zero();
};
RunLog run(cr::CalibrationViewsBehaviour& b, ctl::KinematicRobot& robot, MemorySink& sink) {
  RunLog r;
  double last_motion_s = 0.0;
  std::size_t views = 0;
  while (!b.finished() && robot.read_state().stamp_s < 60.0) {
    const clearbag::JointState s = robot.read_state();
    const JointVector qdot = b.step(s, {}, robot.control_period_s(), robot);
    if (sink.q.size() > views) {
      views = sink.q.size();
      r.last_motion_before_view_s.push_back(last_motion_s);
    }
    if (!qdot.isZero(0.0)) last_motion_s = s.stamp_s;
    r.max_qdot = r.max_qdot.cwiseMax(qdot.cwiseAbs());
    robot.command_joint_velocity(qdot);
    robot.wait_for_next_cycle();
  }
  return r;
}
}  // namespace

TEST(CalibrationViewsBehaviour, VisitsEveryPoseAndRecordsEachViewOnlyAfterTheArmIsStill) {
  const ctl::ArmModel arm(kSawyer);
  std::vector<JointVector> poses(3, kSawyer.q_neutral);
  poses[0][0] += 0.2;
  poses[1][5] -= 0.2;
  poses[2][6] += 0.3;
  MemorySink sink;
  cr::CalibrationViewsBehaviour b(arm, ctl::RobotCell{}, poses, config(), {}, sink);
  ctl::KinematicRobot robot(arm, kSawyer.q_neutral);
  const RunLog r = run(b, robot, sink);
  ASSERT_EQ(b.phase(), cr::CalibrationPhase::kDone) << b.failure();
  EXPECT_EQ(sink.restarts, 1);
  ASSERT_EQ(sink.q.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT((sink.q[i] - poses[i]).cwiseAbs().maxCoeff(), 0.005 + 1e-12) << i;
    EXPECT_GE(sink.t_s[i] - r.last_motion_before_view_s[i], 0.5 - 1e-9) << "not still " << i;
  }
  for (int k = 0; k < 7; ++k) EXPECT_LE(r.max_qdot[k], 0.3 * arm.velocity_limit_rad_s[k] + 1e-12);
}

TEST(CalibrationViewsBehaviour, AFirstMoveThatLeavesTheWorkspaceIsRefusedWithZeroCommanded) {
  // The arm points one way, the pose the other: the straight joint-space line swings the tool
  // through the front, past this cell's x limit.
  const ctl::ArmModel arm(kSawyer);
  JointVector q0 = kSawyer.q_neutral, q1 = kSawyer.q_neutral, mid = kSawyer.q_neutral;
  q0[0] = -1.6;
  q1[0] = 1.6;
  mid[0] = 0.0;
  ctl::RobotCell cell;
  cell.workspace.min_W = {-1.5, -1.5, -0.25};
  cell.workspace.max_W = {std::max(ctl::tool_pose(arm, q0).translation().x(),
                                   ctl::tool_pose(arm, q1).translation().x()) +
                              0.05,
                          1.5, 1.5};
  ASSERT_GT(ctl::tool_pose(arm, mid).translation().x(), cell.workspace.max_W.x());
  MemorySink sink;
  cr::CalibrationViewsBehaviour b(arm, cell, {q1}, config(), {}, sink);
  ctl::KinematicRobot robot(arm, q0);
  const RunLog r = run(b, robot, sink);
  EXPECT_EQ(b.phase(), cr::CalibrationPhase::kRefused);
  EXPECT_NE(b.failure().find("the move from the arm's joint angles to pose 1"), std::string::npos)
      << b.failure();
  EXPECT_TRUE(r.max_qdot.isZero(0.0));
  EXPECT_EQ(robot.q_true(), q0);
  EXPECT_EQ(sink.restarts, 0);  // the previous run's views are kept
}

TEST(CalibrationViewsBehaviour, AViewThatCannotBeRecordedEndsTheRunAndHoldsStill) {
  const ctl::ArmModel arm(kSawyer);
  std::vector<JointVector> poses(2, kSawyer.q_neutral);
  poses[0][0] += 0.1;
  poses[1][0] -= 0.1;
  MemorySink sink;
  sink.fail = true;
  cr::CalibrationViewsBehaviour b(arm, ctl::RobotCell{}, poses, config(), {}, sink);
  ctl::KinematicRobot robot(arm, kSawyer.q_neutral);
  run(b, robot, sink);
  EXPECT_EQ(b.phase(), cr::CalibrationPhase::kFailed);
  EXPECT_NE(b.failure().find("view 1: no camera"), std::string::npos) << b.failure();
  const JointVector q_end = robot.q_true();
  EXPECT_TRUE(b.step(robot.read_state(), {}, 0.005, robot).isZero(0.0));
  EXPECT_LT((q_end - poses[0]).cwiseAbs().maxCoeff(), 0.006);
}

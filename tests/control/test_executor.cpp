#include <gtest/gtest.h>

#include <iostream>
#include <limits>
#include <random>

#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/so3.hpp"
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
GraspPose paper_grasp(double theta = 0.7) {
  GraspPose g;
  g.p_WG << 0.545, 0.086, -0.015;
  g.theta_rad = theta;
  return g;
}
ExecutorConfig fast_config() {
  ExecutorConfig c;  // shorter moves keep the test quick; the sequence is the same
  c.move_duration_s = 4.0;
  c.descend_duration_s = 2.0;
  c.lift_duration_s = 4.0;
  c.hold_s = 1.0;
  return c;
}
std::vector<ExecutorPhase> phases(const std::vector<PhaseTransition>& log) {
  std::vector<ExecutorPhase> out;
  for (const auto& t : log) out.push_back(t.to);
  return out;
}
// A robot whose arm does not move (a stalled or e-stopped arm).
class StuckRobot final : public Robot {
 public:
  explicit StuckRobot(KinematicRobot& inner) : inner_(inner) {}
  JointState read_state() override { return inner_.read_state(); }
  void command_joint_velocity(const JointVector&) override {
    inner_.command_joint_velocity(JointVector::Zero());
  }
  void command_gripper(const GripperCommand& c) override { inner_.command_gripper(c); }
  bool wait_for_next_cycle() override { return inner_.wait_for_next_cycle(); }
  double control_period_s() const override { return inner_.control_period_s(); }
  std::string name() const override { return "stuck"; }

 private:
  KinematicRobot& inner_;
};
}  // namespace

TEST(GraspExecutor, CompletesThePaperSequenceOnTheKinematicRobot) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;  // a fold of bag between the fingers
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), fast_config());
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp());
  EXPECT_TRUE(r.success) << r.abort_reason;
  const std::vector<ExecutorPhase> expect{ExecutorPhase::kOpen,    ExecutorPhase::kPreGrasp,
                                          ExecutorPhase::kDescend, ExecutorPhase::kClose,
                                          ExecutorPhase::kLift,    ExecutorPhase::kHold,
                                          ExecutorPhase::kDone};
  EXPECT_EQ(phases(r.transitions), expect);
  EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
  EXPECT_EQ(r.status_counts[static_cast<int>(ControlStatus::kNanRejected)], 0);
  // ends at the lift pose with theta = 0 (either of the gripper's two equivalent yaws)
  const Eigen::Isometry3d X = tool_pose(sawyer(), robot.q_true());
  EXPECT_LT((X.translation() - Eigen::Vector3d(0.6, 0.2, 0.5)).norm(), 0.002);
  const double a0 = rotation_angle_between(X.linear(), R_WG_from_yaw(0.0));
  const double a1 = rotation_angle_between(X.linear(), R_WG_from_yaw(kPi));
  EXPECT_LT(std::min(a0, a1), 0.02);
  // the gripper stayed closed on the object
  EXPECT_NEAR(robot.read_state().gripper_opening_m, 0.004, 1e-9);
}

// The command carries the last move's duration: the pre-grasp's while moving there, the lift's
// after the speed caps stretched it (0.53 m at 0.15 m/s needs 1.5 x 0.53 / 0.15 = 5.3 s), 0 once
// done.
TEST(GraspExecutor, ReportsTheLiftsDurationAfterTheSpeedCaps) {
  ExecutorConfig c = fast_config();
  c.lift_duration_s = 0.5;  // far too short for the caps
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), c);
  std::vector<double> lift_durations;
  double pregrasp_duration = -1, last_duration = -1;
  Eigen::Vector3d p_lift_start = Eigen::Vector3d::Constant(std::nan(""));
  const ExecutionResult r = run_grasp(
      robot, ex, paper_grasp(), 120.0, [&](const ExecutorCommand& cmd, const JointState& s) {
        if (cmd.phase == ExecutorPhase::kPreGrasp) pregrasp_duration = cmd.move_duration_s;
        if (cmd.phase == ExecutorPhase::kLift) {
          if (lift_durations.empty()) p_lift_start = tool_pose(sawyer(), s.q_rad).translation();
          lift_durations.push_back(cmd.move_duration_s);
        }
        last_duration = cmd.move_duration_s;
      });
  ASSERT_TRUE(r.success) << r.abort_reason;
  EXPECT_GE(pregrasp_duration, c.move_duration_s);
  EXPECT_EQ(last_duration, 0.0) << "finished";
  ASSERT_FALSE(lift_durations.empty());
  for (double d : lift_durations) ASSERT_EQ(d, lift_durations.front()) << "one move, one duration";
  // At least the linear cap's (the yaw's may be longer), and what the lift phase took.
  const double linear_cap_s =
      1.5 * (c.lift_position_m - p_lift_start).norm() / c.max_linear_speed_m_s;
  EXPECT_GE(lift_durations.front(), linear_cap_s - 0.02);
  double t_lift = 0, t_hold = 0;
  for (const auto& t : r.transitions) {
    if (t.to == ExecutorPhase::kLift) t_lift = t.t_s;
    if (t.to == ExecutorPhase::kHold) t_hold = t.t_s;
  }
  EXPECT_GE(t_hold - t_lift, lift_durations.front() - 1e-9);
  EXPECT_LT(t_hold - t_lift, lift_durations.front() + c.settle_timeout_s);
}

// The wrist's turn while the bag hangs from the pads: right_j6's travel during the lift.
double wrist_turn_while_lifting(const ExecutorConfig& config, double theta) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), config);
  double q6_min = 1e9, q6_max = -1e9;
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp(theta), 120.0,
                                      [&](const ExecutorCommand& cmd, const JointState& s) {
                                        if (cmd.phase != ExecutorPhase::kLift) return;
                                        q6_min = std::min(q6_min, s.q_rad[6]);
                                        q6_max = std::max(q6_max, s.q_rad[6]);
                                      });
  EXPECT_TRUE(r.success) << r.abort_reason;
  return q6_max - q6_min;
}

TEST(GraspExecutor, TurnsTheWristBeforeItCarriesTheBag) {
  // From q_neutral (yaw pi/2, j6 1.4 rad below its end) a grasp at yaw 0.86 rad is reached by
  // turning j6 up; the lift's yaw 0 is then only reached by turning back past the start (the other
  // way is past the end of j6). Turning before the grasp (the other half turn) leaves the lift a
  // quarter turn at most, for every yaw.
  ExecutorConfig before = fast_config();
  before.turn_before_carrying = true;  // the default
  ExecutorConfig old = fast_config();
  old.turn_before_carrying = false;                                // the half turn nearer the start
  EXPECT_GT(wrist_turn_while_lifting(old, 0.86), kPi / 2 + 0.15);  // 1.79 rad here
  for (double theta : {-2.5, -1.2, -0.3, 0.0, 0.86, 1.4, 2.2, 3.0})
    EXPECT_LE(wrist_turn_while_lifting(before, theta), kPi / 2 + 0.02) << "theta " << theta;
}

TEST(GraspExecutor, ReachesTheGraspPoseBeforeClosing) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), fast_config());
  ex.set_control_period(robot.control_period_s());
  ex.start(paper_grasp(2.0), 0.0);
  bool checked = false;
  double z_min = 1.0;
  for (int k = 0; k < 20000 && !ex.finished(); ++k) {
    const JointState s = robot.read_state();
    const ExecutorCommand c = ex.update(s, s.stamp_s);
    const Eigen::Isometry3d X = tool_pose(sawyer(), s.q_rad);
    z_min = std::min(z_min, X.translation().z());
    if (c.phase == ExecutorPhase::kClose && !checked) {
      checked = true;
      EXPECT_LT((X.translation() - paper_grasp().p_WG).norm(), 0.002);
      const Eigen::Matrix3d R = X.linear();
      EXPECT_LT(std::min(rotation_angle_between(R, R_WG_from_yaw(2.0)),
                         rotation_angle_between(R, R_WG_from_yaw(2.0 + kPi))),
                0.02);
    }
    robot.command_joint_velocity(c.qdot_rad_s);
    robot.command_gripper(c.gripper);
    robot.wait_for_next_cycle();
  }
  EXPECT_TRUE(checked);
  EXPECT_EQ(ex.phase(), ExecutorPhase::kDone);
  EXPECT_GE(z_min, ex.config().controller.floor_z_m - 1e-9);
}

TEST(GraspExecutor, AbortsWhenTheGripperClosesOnNothing) {
  KinematicRobot robot(sawyer(), sawyer().q_neutral);  // no object
  GraspExecutor ex(sawyer(), fast_config());
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.final_phase, ExecutorPhase::kAborted);
  ASSERT_FALSE(r.transitions.empty());
  EXPECT_EQ(r.transitions.back().from, ExecutorPhase::kClose);
  EXPECT_NE(r.abort_reason.find("closed on nothing"), std::string::npos) << r.abort_reason;
}

TEST(GraspExecutor, ReportsLosingTheObjectWhileLifting) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), fast_config());
  ex.set_control_period(robot.control_period_s());
  ex.start(paper_grasp(), 0.0);
  double lift_start = -1.0;
  for (int k = 0; k < 20000 && !ex.finished(); ++k) {
    const JointState s = robot.read_state();
    const ExecutorCommand c = ex.update(s, s.stamp_s);
    if (c.phase == ExecutorPhase::kLift && lift_start < 0) lift_start = s.stamp_s;
    if (lift_start >= 0 && s.stamp_s > lift_start + 1.0)
      robot.set_object_width(std::nullopt);  // slips out
    robot.command_joint_velocity(c.qdot_rad_s);
    robot.command_gripper(c.gripper);
    robot.wait_for_next_cycle();
  }
  EXPECT_EQ(ex.phase(), ExecutorPhase::kAborted);
  ASSERT_FALSE(ex.transitions().empty());
  EXPECT_EQ(ex.transitions().back().from, ExecutorPhase::kLift);
  EXPECT_EQ(ex.abort_reason(), "lost the object while lifting");
}

TEST(GraspExecutor, AbortsWithAReasonWhenAMoveTimesOut) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  KinematicRobot inner(sawyer(), sawyer().q_neutral, rc);
  StuckRobot robot(inner);
  ExecutorConfig c = fast_config();
  c.settle_timeout_s = 1.0;
  GraspExecutor ex(sawyer(), c);
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.transitions.back().from, ExecutorPhase::kPreGrasp);
  EXPECT_NE(r.abort_reason.find("did not reach the pre-grasp pose"), std::string::npos)
      << r.abort_reason;
  // the timeout is the move duration plus the settle allowance
  // the timeout is the move duration (stretched to the speed caps) plus the settle allowance
  EXPECT_GE(r.transitions.back().t_s - r.transitions[1].t_s,
            c.move_duration_s + c.settle_timeout_s);
  EXPECT_LT(r.transitions.back().t_s - r.transitions[1].t_s, 30.0);
}

TEST(GraspExecutor, AbortsWhenTheGripperDoesNotOpen) {
  KinematicRobotConfig rc;
  rc.gripper_speed_m_s = 0.002;  // 2 mm/s: too slow to open in 3 s from 34 mm
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  robot.command_gripper({0.0, 10.0});
  for (int k = 0; k < 800; ++k) robot.wait_for_next_cycle();  // 4 s of closing
  GraspExecutor ex(sawyer(), fast_config());
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp());
  EXPECT_EQ(r.transitions.back().from, ExecutorPhase::kOpen);
  EXPECT_NE(r.abort_reason.find("did not open"), std::string::npos) << r.abort_reason;
}

TEST(GraspExecutor, NonFiniteInputsAbortInsteadOfThrowing) {
  GraspExecutor ex(sawyer(), fast_config());
  GraspPose g = paper_grasp();
  g.theta_rad = std::numeric_limits<double>::quiet_NaN();
  ex.start(g, 0.0);
  JointState s;
  s.q_rad = sawyer().q_neutral;
  s.gripper_opening_m = 0.042;
  ExecutorCommand c = ex.update(s, 0.0);
  EXPECT_TRUE(c.finished);
  EXPECT_EQ(ex.abort_reason(), "grasp pose is not finite");
  EXPECT_EQ(c.qdot_rad_s, JointVector::Zero());

  ex.start(paper_grasp(), 0.0);
  c = ex.update(s, 0.0);
  EXPECT_FALSE(c.finished);
  s.q_rad[3] = std::numeric_limits<double>::quiet_NaN();
  c = ex.update(s, 0.005);
  EXPECT_TRUE(c.finished);
  EXPECT_EQ(ex.abort_reason(), "joint state is not finite");
  EXPECT_TRUE(c.qdot_rad_s.allFinite());
}

TEST(ExecutorConfig, ValidateNamesTheBadField) {
  ExecutorConfig c;
  c.close_force_n = -2.0;
  {
    const std::string msg = clearbag::test::config_error([&] { GraspExecutor ex(sawyer(), c); });
    EXPECT_NE(msg.find("close_force_n"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
}

TEST(KinematicRobot, IntegratesCommandsWithDelayAndClampsToLimits) {
  KinematicRobotConfig rc;
  rc.delay_cycles = 2;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  JointVector v = JointVector::Zero();
  v[0] = 0.5;
  robot.command_joint_velocity(v);
  robot.wait_for_next_cycle();
  robot.wait_for_next_cycle();
  EXPECT_EQ(robot.q_true(), sawyer().q_neutral);  // still in flight
  robot.wait_for_next_cycle();
  EXPECT_NEAR(robot.q_true()[0] - sawyer().q_neutral[0], 0.5 * 0.005, 1e-15);
  // position limits hold whatever is commanded
  v.setZero();
  v[5] = 3.0;
  robot.command_joint_velocity(v);
  for (int k = 0; k < 2000; ++k) robot.wait_for_next_cycle();
  EXPECT_LE(robot.q_true()[5], sawyer().upper_rad[5]);
  // NaN commands are ignored
  v[0] = std::numeric_limits<double>::quiet_NaN();
  robot.command_joint_velocity(v);
  robot.wait_for_next_cycle();
  EXPECT_TRUE(robot.q_true().allFinite());
}

TEST(KinematicRobot, NoiseIsReproducibleFromTheSeed) {
  KinematicRobotConfig rc;
  rc.position_noise_rad = 1e-3;
  rc.seed = 99;
  KinematicRobot a(sawyer(), sawyer().q_neutral, rc), b(sawyer(), sawyer().q_neutral, rc);
  EXPECT_EQ(a.read_state().q_rad, b.read_state().q_rad);
  EXPECT_NE(a.read_state().q_rad, a.q_true());
}

TEST(KinematicRobot, GripperMovesAtItsSpeedAndStopsOnTheObject) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.01;
  rc.gripper_speed_m_s = 0.05;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  robot.command_gripper({0.0, 12.0});
  robot.wait_for_next_cycle();
  EXPECT_NEAR(robot.read_state().gripper_opening_m, 0.042 - 0.05 * 0.005, 1e-12);
  EXPECT_EQ(robot.read_state().gripper_force_n, 0.0);
  for (int k = 0; k < 400; ++k) robot.wait_for_next_cycle();
  EXPECT_NEAR(robot.read_state().gripper_opening_m, 0.01, 1e-12);
  EXPECT_EQ(robot.read_state().gripper_force_n, 12.0);
}

TEST(GraspExecutor, CompletesForGraspsAcrossThePaperWorkspace) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dxy(-0.10, 0.10), dth(0.0, kPi);
  for (int k = 0; k < 6; ++k) {
    KinematicRobotConfig rc;
    rc.object_width_m = 0.003;
    KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
    GraspExecutor ex(sawyer(), fast_config());
    GraspPose g = paper_grasp(dth(rng));
    g.p_WG += Eigen::Vector3d(dxy(rng), dxy(rng), 0.0);
    const ExecutionResult r = run_grasp(robot, ex, g);
    EXPECT_TRUE(r.success) << "grasp " << g.p_WG.transpose() << " theta " << g.theta_rad << ": "
                           << r.abort_reason;
    EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
  }
}

TEST(GraspExecutor, RefusesUnreachableGraspsAtOnce) {
  KinematicRobot robot(sawyer(), sawyer().q_neutral);
  GraspExecutor ex(sawyer(), fast_config());
  GraspPose g = paper_grasp();
  g.p_WG.z() = -0.10;  // 8.5 cm into the table
  ExecutionResult r = run_grasp(robot, ex, g);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.abort_reason.find("below the workspace floor"), std::string::npos) << r.abort_reason;
  EXPECT_EQ(r.cycles, 1);
  g.p_WG << 2.5, 0.0, 0.0;
  r = run_grasp(robot, ex, g);
  EXPECT_NE(r.abort_reason.find("beyond the arm's reach"), std::string::npos) << r.abort_reason;
}

namespace {
// A gripper that ignores commands (unplugged, or a latency longer than the close timeout).
class DeafGripperRobot final : public Robot {
 public:
  explicit DeafGripperRobot(KinematicRobot& inner) : inner_(inner) {}
  JointState read_state() override { return inner_.read_state(); }
  void command_joint_velocity(const JointVector& v) override { inner_.command_joint_velocity(v); }
  void command_gripper(const GripperCommand&) override {}
  bool wait_for_next_cycle() override { return inner_.wait_for_next_cycle(); }
  double control_period_s() const override { return inner_.control_period_s(); }
  std::string name() const override { return "deaf-gripper"; }

 private:
  KinematicRobot& inner_;
};
}  // namespace

TEST(GraspExecutor, AGripperThatNeverClosesIsNotTakenForAGrasp) {
  KinematicRobot inner(sawyer(), sawyer().q_neutral);  // starts open, stays open
  DeafGripperRobot robot(inner);
  GraspExecutor ex(sawyer(), fast_config());
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.transitions.back().from, ExecutorPhase::kClose);
  EXPECT_NE(r.abort_reason.find("gripper did not close"), std::string::npos) << r.abort_reason;
}

TEST(GraspExecutor, CompletesWithDelayAndNoise) {
  KinematicRobotConfig rc;
  rc.object_width_m = 0.004;
  rc.delay_cycles = 3;
  rc.velocity_noise_rad_s = 0.002;
  rc.position_noise_rad = 1e-4;
  rc.seed = 5;
  KinematicRobot robot(sawyer(), sawyer().q_neutral, rc);
  GraspExecutor ex(sawyer(), fast_config());
  const ExecutionResult r = run_grasp(robot, ex, paper_grasp(1.9));
  EXPECT_TRUE(r.success) << r.abort_reason;
  EXPECT_LE(r.max_joint_speed_ratio, 1.0 + 1e-12);
}

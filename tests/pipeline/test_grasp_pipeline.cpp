// The grasp pipeline on the kinematic robot: the reachability choice, stepping by hand against the
// blocking loop, the outcome report, and bad input.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"
#include "common/reachability_script.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::pipeline;

namespace {

// Frames stamped with the robot's time; the scripted planner ignores their pixels.
class ClockCamera final : public Camera {
 public:
  explicit ClockCamera(const control::KinematicRobot& robot) : robot_(robot) {}
  std::optional<RgbdFrame> next_frame() override {
    RgbdFrame f;
    f.color_bgr = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
    f.stamp_s = robot_.time_s();
    return f;
  }
  std::string name() const override { return "clock"; }

 private:
  const control::KinematicRobot& robot_;
};

control::KinematicRobot make_robot(const control::ArmModel& model) {
  control::KinematicRobotConfig rc;
  rc.object_width_m = 0.006;  // film between the fingers once they close
  return control::KinematicRobot(model, model.q_neutral, rc);
}

}  // namespace

// The dry run says the decision's lift ends at the wrist limit; the pipeline executes the
// smaller, reachable cluster instead, and the kinematic arm carries it through to done.
TEST(GraspPipeline, ReplacesAnUnreachableDecisionByTheReachableClusterOnTheKinematicRobot) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobot robot = make_robot(model);
  ClockCamera camera(robot);
  test::ScriptedPlanner planner;
  GraspPipeline p(model, test::reachability_scene_config());
  const PipelineOutcome& out = run_pipeline(p, robot, &camera, &planner);

  ASSERT_TRUE(p.perception().decision);
  const GraspPose decided = p.perception().decision->cluster.pose;
  EXPECT_LT((decided.p_WG - test::unreachable_grasp().p_WG).norm(), 1e-9);
  EXPECT_EQ(p.perception().frames, 29);  // 20 of 29 in one cluster: the early decision
  ASSERT_TRUE(out.choice);
  EXPECT_TRUE(out.choice->replaced);
  ASSERT_EQ(out.choice->tried.size(), 2u);
  EXPECT_EQ(out.choice->tried[0].abort, control::AbortReason::kLiftPoseNotReached)
      << out.choice->tried[0].message;
  EXPECT_EQ(out.choice->tried[1].abort, control::AbortReason::kNone)
      << out.choice->tried[1].message;
  EXPECT_LT((out.choice->grasp.p_WG - test::reachable_grasp().p_WG).norm(), 1e-9);
  EXPECT_NEAR(out.choice->grasp.theta_rad, test::reachable_grasp().theta_rad, 0.05);
  EXPECT_EQ(out.result, PipelineResult::kGraspDone) << out.execution.abort_reason;
  EXPECT_EQ(out.abort, control::AbortReason::kNone);
  EXPECT_TRUE(p.finished());
  std::printf(
      "[ measured ] kinematic robot: chose (%.9f, %.9f) m, %.6f rad after %zu dry runs (%.3f s "
      "wall)\n",
      out.choice->grasp.p_WG.x(), out.choice->grasp.p_WG.y(), out.choice->grasp.theta_rad,
      out.choice->tried.size(), out.choice->wall_s);

  // With the check off the decision stands, and its lift stops short of the lift pose.
  auto off = test::reachability_scene_config();
  off.reachability.enabled = false;
  control::KinematicRobot robot2 = make_robot(model);
  ClockCamera camera2(robot2);
  test::ScriptedPlanner planner2;
  GraspPipeline q(model, off);
  const PipelineOutcome& out2 = run_pipeline(q, robot2, &camera2, &planner2);
  ASSERT_TRUE(out2.choice);
  EXPECT_FALSE(out2.choice->replaced);
  EXPECT_TRUE(out2.choice->tried.empty());
  EXPECT_EQ(out2.choice->grasp.p_WG, decided.p_WG);
  EXPECT_EQ(out2.result, PipelineResult::kAborted);
  EXPECT_EQ(out2.abort, control::AbortReason::kLiftPoseNotReached) << out2.execution.abort_reason;
}

// A caller that receives proposals from elsewhere (the ROS node) and steps the pipeline once per
// cycle gets the commands of the blocking loop, cycle for cycle.
TEST(GraspPipeline, SteppedByHandWithProposalsEqualsTheBlockingLoop) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobot a = make_robot(model), b = make_robot(model);
  ClockCamera camera(a);
  test::ScriptedPlanner planner;
  GraspPipeline pa(model, test::reachability_scene_config()),
      pb(model, test::reachability_scene_config());
  std::vector<JointVector> commands_a;
  PipelineObservers obs;
  obs.execute_cycle = [&](const control::ExecutorCommand& cmd, const JointState&) {
    commands_a.push_back(cmd.qdot_rad_s);
  };
  run_pipeline(pa, a, &camera, &planner, obs);

  pb.set_control_period(b.control_period_s());
  pb.start(b.read_state().stamp_s);
  std::vector<JointVector> commands_b;
  long k = 0;
  for (int cycle = 0; cycle < 100000; ++cycle) {
    const JointState s = b.read_state();
    if (pb.frame_due(s.stamp_s)) {  // a vision node's message for the frame of this cycle
      GraspProposal best;
      best.pose = test::scripted_grasp(k++);
      best.stamp_s = s.stamp_s;
      pb.add_proposal(best);
    }
    const PipelineCommand cmd = pb.step(s);
    ASSERT_TRUE(cmd.qdot_rad_s.allFinite());
    b.command_joint_velocity(cmd.qdot_rad_s);
    b.command_gripper(cmd.gripper);
    if (cmd.executing) commands_b.push_back(cmd.qdot_rad_s);
    if (cmd.finished) break;
    ASSERT_TRUE(b.wait_for_next_cycle());
  }
  ASSERT_TRUE(pb.finished());
  EXPECT_EQ(pb.outcome().result, pa.outcome().result);
  ASSERT_EQ(commands_b.size(), commands_a.size());
  for (std::size_t i = 0; i < commands_a.size(); ++i)
    ASSERT_EQ(commands_b[i], commands_a[i]) << "cycle " << i;
  EXPECT_EQ(pb.outcome().choice->grasp.p_WG, pa.outcome().choice->grasp.p_WG);
}

// No grasp in any frame: perception ends max_perceive_s after the first frame with the outcome
// "no grasp found"; the arm never moved.
TEST(GraspPipeline, FramesWithoutAGraspEndInNoGraspFoundAndTheArmStaysStill) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobot robot = make_robot(model);
  PipelineConfig c;
  c.max_perceive_s = 1.0;
  GraspPipeline p(model, c);
  p.set_control_period(robot.control_period_s());
  p.start(0.0);
  for (int cycle = 0; cycle < 1000 && !p.finished(); ++cycle) {
    const JointState s = robot.read_state();
    if (p.frame_due(s.stamp_s)) p.add_no_grasp("no_ball", s.stamp_s);
    const PipelineCommand cmd = p.step(s);
    EXPECT_EQ(cmd.qdot_rad_s, JointVector::Zero());
    EXPECT_EQ(cmd.gripper.opening_m, c.executor.open_opening_m);
    robot.command_joint_velocity(cmd.qdot_rad_s);
    ASSERT_TRUE(robot.wait_for_next_cycle());
  }
  ASSERT_TRUE(p.finished());
  EXPECT_EQ(p.outcome().result, PipelineResult::kNoGraspFound);
  EXPECT_FALSE(p.outcome().choice);
  EXPECT_EQ(p.perception().no_grasp_reasons.at("no_ball"), 31);  // 0 .. 1 s at 30 Hz
  EXPECT_EQ(robot.q_true(), model.q_neutral);
}

// The robot stops taking commands while the executor runs: the outcome says so, typed.
TEST(GraspPipeline, ARobotThatStopsEndsTheRunAbortedWithRobotStopped) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobotConfig rc;
  rc.max_time_s = 3.0;  // wait_for_next_cycle() is false after 3 s
  control::KinematicRobot robot(model, model.q_neutral, rc);
  GraspPipeline p(model, PipelineConfig{});
  p.start_with_grasp(test::reachable_grasp(), 0.0);
  const PipelineOutcome& out = run_pipeline(p, robot, nullptr, nullptr, {}, /*restart=*/false);
  EXPECT_EQ(out.result, PipelineResult::kAborted);
  EXPECT_EQ(out.abort, control::AbortReason::kRobotStopped);
  ASSERT_FALSE(out.execution.transitions.empty());
  EXPECT_EQ(out.execution.transitions.back().abort, control::AbortReason::kRobotStopped);
  EXPECT_EQ(out.execution.transitions.back().to, control::ExecutorPhase::kAborted);
}

TEST(GraspPipeline, RejectsABadConfigNamingTheField) {
  PipelineConfig c;
  c.reachability.min_cluster_size = 0;
  EXPECT_NE(test::config_error([&] { c.validate(); }).find("min_cluster_size"), std::string::npos);
  c = PipelineConfig{};
  c.max_perceive_s = -1;
  EXPECT_NE(test::config_error([&] { c.validate(); }).find("max_perceive_s"), std::string::npos);
  const control::ArmModel model(clearbag::sawyer_description());
  EXPECT_THROW(GraspPipeline(model, c), ConfigError);
  GraspPipeline ok(model, PipelineConfig{});
  ok.start(0.0);
  EXPECT_THROW(ok.choose(model.q_neutral), InputError);  // nothing decided yet
}

// The closed loop on the kinematic robot with synthetic frames (no simulator), and the failure
// classification on hand-made evidence.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/trials/closed_loop.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::trials;
using control::ExecutorPhase;

namespace {

struct SyntheticRig {
  vision::SyntheticScene scene;
  RgbdFrame frame;
  std::shared_ptr<const CameraModel> camera;
  SyntheticRig() {
    scene.creases = {vision::SyntheticCrease{{820.0, 300.0}, 0.6, 220.0, 7.0, 0.03}};
    frame = vision::draw_synthetic_frame(scene);
    camera = std::make_shared<ScaleShiftCameraModel>(ScaleShiftCameraModel::paper_full_frame());
    frame.camera_model = camera;
  }
  // Frames stamped by the robot's clock; the same picture each time (the scene does not move).
  std::function<RgbdFrame(double)> source() const {
    return [this](double) { return frame; };
  }
};

}  // namespace

TEST(ClosedLoop, KinematicRobotWithSyntheticFramesGraspsTheCreaseAndLifts) {
  SyntheticRig rig;
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobotConfig rc;
  rc.object_width_m = 0.004;  // film between the fingers once they close
  control::KinematicRobot robot(model, model.q_neutral, rc);
  FunctionCamera camera([&] { return robot.time_s(); }, rig.source(), "synthetic");
  auto planner = vision::make_classical_planner("classical");
  ClosedLoopConfig config;

  const PerceptionResult p = perceive(camera, *planner, config, &robot);
  ASSERT_TRUE(p.decision) << "no decision after " << p.frames << " frames";
  EXPECT_TRUE(p.decision->early);
  EXPECT_GE(p.frames, config.denoiser.early_min_count);
  // Frames come at 30 Hz of the robot's clock: the decision time is (frames - 1) / 30 s.
  EXPECT_NEAR(p.decide_time_s, (p.frames - 1) / 30.0, 0.006);
  EXPECT_NEAR(robot.time_s(), p.decide_time_s, 0.006);
  // Independent reference: the crease centre through the camera model.
  const Eigen::Vector3d p_W_crease = *rig.camera->pixel_to_world(rig.scene.creases[0].centre_px);
  const GraspPose g = p.decision->cluster.pose;
  EXPECT_LT((g.p_WG.head<2>() - p_W_crease.head<2>()).norm(), 0.01);
  EXPECT_NEAR(g.p_WG.z(), -0.015, 1e-9);
  EXPECT_LT(undirected_angle_distance(
                g.theta_rad, rig.camera->image_angle_to_yaw(rig.scene.creases[0].centre_px, 0.6)),
            0.1);

  const auto result = execute(robot, g, config);
  EXPECT_TRUE(result.success) << result.abort_reason;
  EXPECT_EQ(result.final_phase, ExecutorPhase::kDone);
  const Eigen::Isometry3d X_WE = control::tool_pose(model, robot.q_true());
  EXPECT_LT((X_WE.translation() - config.executor.lift_position_m).norm(), 0.003);
  EXPECT_LE(result.max_joint_speed_ratio, 1.0 + 1e-9);

  TrialEvidence ev;
  ev.executor_done = result.success;
  EXPECT_EQ(classify_failure(ev), FailureMode::kNone);
}

TEST(ClosedLoop, NoBallInTheFramesMeansNoGraspAfterTheWindow) {
  SyntheticRig rig;
  rig.scene.draw_ball = false;
  rig.frame = vision::draw_synthetic_frame(rig.scene);
  rig.frame.camera_model = rig.camera;
  double t = 0.0;
  FunctionCamera camera(
      [&] {
        const double now = t;
        t += 1.0 / 30;
        return now;
      },
      rig.source());
  auto planner = vision::make_classical_planner("classical");
  ClosedLoopConfig config;
  config.max_perceive_s = 1.0;
  const PerceptionResult p = perceive(camera, *planner, config);
  EXPECT_FALSE(p.decision);
  EXPECT_EQ(p.frames, 31);  // 0 .. 1 s at 30 Hz
  EXPECT_EQ(p.no_grasp_reasons.at("no_ball"), 31);
}

TEST(ClosedLoop, ExecutionWithNothingBetweenTheFingersIsAMiss) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobot robot(model, model.q_neutral);
  ClosedLoopConfig config;
  // The per-cycle observer (control::run_grasp's) sees every cycle once, with the phases of the
  // log.
  int cycles = 0;
  std::vector<ExecutorPhase> phases;
  double last_stamp = -1.0;
  bool stamps_increase = true;
  const auto result = execute(robot, GraspPose{{0.6, 0.05, -0.015}, 1.0}, config,
                              [&](const control::ExecutorCommand& cmd, const JointState& s) {
                                ++cycles;
                                if (phases.empty() || phases.back() != cmd.phase)
                                  phases.push_back(cmd.phase);
                                stamps_increase = stamps_increase && s.stamp_s > last_stamp;
                                last_stamp = s.stamp_s;
                              });
  EXPECT_EQ(cycles, result.cycles);
  EXPECT_TRUE(stamps_increase);
  std::vector<ExecutorPhase> logged;
  for (const auto& tr : result.transitions) logged.push_back(tr.to);
  // The phases seen, in order, are those of the log (open lasts no cycle: this gripper opens at
  // once).
  std::size_t k = 0;
  for (const auto ph : phases) {
    while (k < logged.size() && logged[k] != ph) ++k;
    EXPECT_LT(k, logged.size()) << "phase " << control::to_string(ph) << " not in the log's order";
  }
  ASSERT_FALSE(phases.empty());
  EXPECT_EQ(phases.back(), ExecutorPhase::kAborted);
  EXPECT_NE(std::find(phases.begin(), phases.end(), ExecutorPhase::kClose), phases.end());
  EXPECT_FALSE(result.success);
  TrialEvidence ev;
  ev.executor_done = false;
  ev.abort_phase = aborted_from(result.transitions);
  ev.abort = result.abort;
  EXPECT_EQ(ev.abort_phase, ExecutorPhase::kClose);
  EXPECT_EQ(classify_failure(ev), FailureMode::kMissed);
}

TEST(ClosedLoop, RejectsABadConfigNamingTheField) {
  ClosedLoopConfig c;
  c.frame_rate_hz = 0;
  {
    const std::string msg = clearbag::test::config_error([&] { c.validate(); });
    EXPECT_NE(msg.find("frame_rate_hz"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
}

// classify_failure on hand-made evidence: one case per failure mode and the precedence rules.
TEST(OutcomeClassification, HandMadeStates) {
  auto base = [] {
    TrialEvidence e;
    e.executor_done = true;
    e.film_caught_at_close = true;
    e.film_held_at_lift = true;
    e.lifted_and_held = true;
    e.ball_only = false;
    return e;
  };
  EXPECT_EQ(classify_failure(base()), FailureMode::kNone);

  auto e = base();
  e.unstable = true;  // unstable wins over everything, even a "success"
  EXPECT_EQ(classify_failure(e), FailureMode::kUnstable);

  e = base();
  e.grasp_found = false;
  EXPECT_EQ(classify_failure(e), FailureMode::kNoGraspFound);

  e = base();  // executor done but the bag is not up: lost while lifting
  e.lifted_and_held = false;
  EXPECT_EQ(classify_failure(e), FailureMode::kSlippedWhileLifting);

  e.film_held_at_lift = false;  // caught at the closure, gone before the lift began
  EXPECT_EQ(classify_failure(e), FailureMode::kSlippedWhileClosing);

  e.film_caught_at_close = false;  // nothing caught at all
  e.film_held_at_lift = false;
  EXPECT_EQ(classify_failure(e), FailureMode::kMissed);

  e = base();
  e.lifted_and_held = false;
  e.ball_only = true;
  e.film_caught_at_close = false;
  EXPECT_EQ(classify_failure(e), FailureMode::kBallOnly);

  e = base();
  e.collision = true;
  EXPECT_EQ(classify_failure(e), FailureMode::kCollision);

  // Aborts before the closure are the executor's: the ground truth (nothing caught) is moot.
  e = base();
  e.executor_done = false;
  e.lifted_and_held = false;
  e.film_caught_at_close = false;
  e.abort_phase = ExecutorPhase::kPreGrasp;
  e.abort = control::AbortReason::kPreGraspNotReached;
  EXPECT_EQ(classify_failure(e), FailureMode::kTimeout);
  e.joint_limit_cycles = 500;
  EXPECT_EQ(classify_failure(e), FailureMode::kJointLimit);

  // Without ground truth (a real or kinematic robot): the executor's own judgement.
  TrialEvidence r;
  r.executor_done = false;
  r.abort_phase = ExecutorPhase::kLift;
  r.abort = control::AbortReason::kLostWhileLifting;
  EXPECT_EQ(classify_failure(r), FailureMode::kSlippedWhileLifting);
  r.abort_phase = ExecutorPhase::kClose;
  r.abort = control::AbortReason::kClosedOnNothing;
  EXPECT_EQ(classify_failure(r), FailureMode::kMissed);
  r.abort_phase = ExecutorPhase::kHold;
  r.abort = control::AbortReason::kRunTimeLimit;
  EXPECT_EQ(classify_failure(r), FailureMode::kTimeout);
}

// The classification reads the executor's typed reason only: a real abort record, and one of every
// reason, give the same mode whatever their messages say.
TEST(OutcomeClassification, ARewordedAbortMessageCannotChangeTheMode) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobot robot(model, model.q_neutral);  // nothing between the fingers
  control::ExecutionResult r =
      execute(robot, GraspPose{{0.6, 0.05, -0.015}, 1.0}, ClosedLoopConfig{});
  ASSERT_EQ(r.abort, control::AbortReason::kClosedOnNothing) << r.abort_reason;
  const FailureMode before = classify_failure(evidence_from_execution(r));
  EXPECT_EQ(before, FailureMode::kMissed);
  r.abort_reason = "the fingers met no film (lost the object while lifting, joint limit)";
  for (auto& t : r.transitions) t.reason = "reworded: " + t.reason + " lost the object";
  EXPECT_EQ(classify_failure(evidence_from_execution(r)), before);

  for (int k = 0; k < control::kAbortReasonCount; ++k) {
    const auto reason = static_cast<control::AbortReason>(k);
    for (const auto phase :
         {ExecutorPhase::kPreGrasp, ExecutorPhase::kClose, ExecutorPhase::kLift}) {
      control::ExecutionResult a;
      a.final_phase = ExecutorPhase::kAborted;
      a.abort = reason;
      a.abort_reason = control::abort_message(reason, "as written");
      a.transitions.push_back({1.0, phase, ExecutorPhase::kAborted, a.abort_reason, reason});
      control::ExecutionResult b = a;
      b.abort_reason = "gripper closed on nothing; lost the object; joint limit";
      b.transitions.back().reason = b.abort_reason;
      EXPECT_EQ(classify_failure(evidence_from_execution(a)),
                classify_failure(evidence_from_execution(b)))
          << control::to_string(reason) << " from " << control::to_string(phase);
    }
  }
  // Every reason has its own name and a sentence.
  for (int k = 1; k < control::kAbortReasonCount; ++k) {
    const auto reason = static_cast<control::AbortReason>(k);
    EXPECT_STRNE(control::to_string(reason), "unknown");
    EXPECT_FALSE(control::abort_message(reason).empty());
  }
}

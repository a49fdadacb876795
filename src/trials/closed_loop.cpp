#include "clearbag/trials/closed_loop.hpp"

#include "clearbag/core/robot_description.hpp"

namespace clearbag::trials {

using control::AbortReason;
using control::ExecutorPhase;

PerceptionResult perceive(Camera& camera, GraspPlanner& planner, const ClosedLoopConfig& config,
                          Robot* hold_robot, const FrameObserver& observer) {
  pipeline::GraspPipeline p(control::ArmModel(clearbag::sawyer_description()), config);
  pipeline::PipelineObservers obs;
  obs.frame = observer;
  if (hold_robot)
    pipeline::run_pipeline(p, *hold_robot, &camera, &planner, obs, true,
                           pipeline::RunUntil::kDecided);
  else
    pipeline::perceive_without_robot(p, camera, planner, obs);
  return p.perception();
}

control::ExecutionResult execute(Robot& robot, const GraspPose& grasp,
                                 const ClosedLoopConfig& config, const CycleObserver& observer) {
  pipeline::GraspPipeline p(control::ArmModel(clearbag::sawyer_description()), config);
  p.start_with_grasp(grasp, robot.read_state().stamp_s);
  pipeline::PipelineObservers obs;
  obs.execute_cycle = observer;
  return pipeline::run_pipeline(p, robot, nullptr, nullptr, obs, /*restart=*/false).execution;
}

ExecutorPhase aborted_from(const std::vector<control::PhaseTransition>& log) {
  for (auto it = log.rbegin(); it != log.rend(); ++it)
    if (it->to == ExecutorPhase::kAborted) return it->from;
  return ExecutorPhase::kIdle;
}

TrialEvidence evidence_from_execution(const control::ExecutionResult& r) {
  TrialEvidence e;
  e.executor_done = r.success;
  e.abort_phase = aborted_from(r.transitions);
  e.abort = r.abort;
  e.joint_limit_cycles = r.status_counts[static_cast<int>(control::ControlStatus::kJointLimit)];
  return e;
}

namespace {
// The executor's own judgement, for robots without ground truth and for aborts before closing.
FailureMode from_executor(const TrialEvidence& e) {
  if (e.executor_done) return FailureMode::kNone;
  switch (e.abort) {
    case AbortReason::kLostWhileLifting:
    case AbortReason::kLostWhileHolding:
      return FailureMode::kSlippedWhileLifting;
    case AbortReason::kClosedOnNothing:
      return FailureMode::kMissed;
    default:
      break;
  }
  // A move that did not arrive while joints sat at their limits for more than 0.1 s of cycles.
  const bool move_phase = e.abort_phase == ExecutorPhase::kPreGrasp ||
                          e.abort_phase == ExecutorPhase::kDescend ||
                          e.abort_phase == ExecutorPhase::kLift;
  if (move_phase && e.joint_limit_cycles > 20) return FailureMode::kJointLimit;
  return FailureMode::kTimeout;
}
}  // namespace

FailureMode classify_failure(const TrialEvidence& e) {
  if (e.unstable) return FailureMode::kUnstable;
  if (!e.grasp_found) return FailureMode::kNoGraspFound;
  if (e.collision) return FailureMode::kCollision;
  const bool before_close =
      !e.executor_done &&
      (e.abort_phase == ExecutorPhase::kIdle || e.abort_phase == ExecutorPhase::kOpen ||
       e.abort_phase == ExecutorPhase::kPreGrasp || e.abort_phase == ExecutorPhase::kDescend);
  if (before_close || !e.lifted_and_held.has_value()) return from_executor(e);
  // Ground truth decides from the closure on.
  if (*e.lifted_and_held) return e.executor_done ? FailureMode::kNone : from_executor(e);
  if (e.ball_only.value_or(false)) return FailureMode::kBallOnly;
  if (e.film_caught_at_close.has_value() && !*e.film_caught_at_close) return FailureMode::kMissed;
  if (e.film_held_at_lift.has_value() && !*e.film_held_at_lift)
    return FailureMode::kSlippedWhileClosing;
  return FailureMode::kSlippedWhileLifting;
}

}  // namespace clearbag::trials

#include "clearbag/trials/closed_loop.hpp"

#include <chrono>
#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::trials {

using control::ExecutorPhase;

void ClosedLoopConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("ClosedLoopConfig." + what); };
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz) || frame_rate_hz > 1000)
    bad("frame_rate_hz: expected (0, 1000] Hz, got " + std::to_string(frame_rate_hz));
  if (!(max_perceive_s > 0) || !std::isfinite(max_perceive_s))
    bad("max_perceive_s: expected a finite value > 0 s, got " + std::to_string(max_perceive_s));
  if (!(max_execute_s > 0) || !std::isfinite(max_execute_s))
    bad("max_execute_s: expected a finite value > 0 s, got " + std::to_string(max_execute_s));
  denoiser.validate();
  executor.validate();
}

PerceptionResult perceive(Camera& camera, GraspPlanner& planner, const ClosedLoopConfig& config,
                          Robot* hold_robot, const FrameObserver& observer) {
  config.validate();
  PerceptionResult r;
  control::Denoiser denoiser(config.denoiser);
  const double frame_period_s = 1.0 / config.frame_rate_hz;
  const GripperCommand open{config.executor.open_opening_m, config.executor.close_force_n};
  std::optional<double> t_first;
  double t_last = 0.0;
  double t_next = hold_robot ? hold_robot->read_state().stamp_s : 0.0;
  for (;;) {
    if (hold_robot) {
      // The arm waits (zero velocity, gripper open) while the camera runs.
      bool alive = true;
      hold_robot->command_gripper(open);
      while (hold_robot->read_state().stamp_s + 1e-9 < t_next) {
        hold_robot->command_joint_velocity(JointVector::Zero());
        if (!hold_robot->wait_for_next_cycle()) {
          alive = false;
          break;
        }
      }
      if (!alive) break;
    }
    std::optional<RgbdFrame> frame = camera.next_frame();
    if (!frame) break;
    const double t = frame->stamp_s;
    if (!t_first) t_first = t;
    if (t - *t_first > config.max_perceive_s + 1e-9) break;
    t_last = t;
    const auto w0 = std::chrono::steady_clock::now();
    PlanResult plan = planner.plan(*frame);
    r.planner_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    ++r.frames;
    if (plan.found()) {
      if (!plan.proposals.front().pose) map_proposals_to_world(*frame, plan.proposals);
      const GraspProposal& best = plan.proposals.front();
      if (best.pose) {
        ++r.frames_with_grasp;
        denoiser.add(*best.pose, t);
      } else {
        ++r.no_grasp_reasons["not_mappable"];
      }
    } else {
      ++r.no_grasp_reasons[plan.no_grasp_reason.empty() ? "unknown" : plan.no_grasp_reason];
    }
    if (observer) observer(*frame, plan);
    r.last_frame = std::move(frame);
    r.last_plan = std::move(plan);
    if (denoiser.decision()) break;
    // A fixed 30 Hz grid from the first frame (a frame comes at the first cycle at or after it).
    t_next = *t_first + static_cast<double>(r.frames) * frame_period_s;
  }
  if (!denoiser.decision() && denoiser.size() > 0) denoiser.decide_now(t_last);
  r.decision = denoiser.decision();
  if (r.decision && t_first) r.decide_time_s = t_last - *t_first;
  r.clusters = denoiser.clusters();
  r.window = denoiser.window();
  return r;
}

control::ExecutionResult execute(Robot& robot, const GraspPose& grasp, const ClosedLoopConfig& config,
                                 const CycleObserver& observer) {
  config.validate();
  const control::ArmModel model(clearbag::sawyer_description());
  control::GraspExecutor executor(model, config.executor);
  return control::run_grasp(robot, executor, grasp, config.max_execute_s, observer);
}

ExecutorPhase aborted_from(const std::vector<control::PhaseTransition>& log) {
  for (auto it = log.rbegin(); it != log.rend(); ++it)
    if (it->to == ExecutorPhase::kAborted) return it->from;
  return ExecutorPhase::kIdle;
}

namespace {
bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

// The executor's own judgement, for robots without ground truth and for aborts before closing.
FailureMode from_executor(const TrialEvidence& e) {
  if (e.executor_done) return FailureMode::kNone;
  const bool move_phase = e.abort_phase == ExecutorPhase::kPreGrasp || e.abort_phase == ExecutorPhase::kDescend ||
                          e.abort_phase == ExecutorPhase::kLift;
  if (contains(e.abort_reason, "lost the object")) return FailureMode::kSlippedWhileLifting;
  if (e.abort_phase == ExecutorPhase::kClose && contains(e.abort_reason, "nothing")) return FailureMode::kMissed;
  // A move that did not arrive while joints sat at their limits for more than 0.1 s of cycles.
  if ((move_phase && e.joint_limit_cycles > 20) || contains(e.abort_reason, "joint limit"))
    return FailureMode::kJointLimit;
  return FailureMode::kTimeout;
}
}  // namespace

FailureMode classify_failure(const TrialEvidence& e) {
  if (e.unstable) return FailureMode::kUnstable;
  if (!e.grasp_found) return FailureMode::kNoGraspFound;
  if (e.collision) return FailureMode::kCollision;
  const bool before_close = !e.executor_done &&
                            (e.abort_phase == ExecutorPhase::kIdle || e.abort_phase == ExecutorPhase::kOpen ||
                             e.abort_phase == ExecutorPhase::kPreGrasp || e.abort_phase == ExecutorPhase::kDescend);
  if (before_close || !e.lifted_and_held.has_value()) return from_executor(e);
  // Ground truth decides from the closure on.
  if (*e.lifted_and_held) return e.executor_done ? FailureMode::kNone : from_executor(e);
  if (e.ball_only.value_or(false)) return FailureMode::kBallOnly;
  if (e.film_caught_at_close.has_value() && !*e.film_caught_at_close) return FailureMode::kMissed;
  if (e.film_held_at_lift.has_value() && !*e.film_held_at_lift) return FailureMode::kSlippedWhileClosing;
  return FailureMode::kSlippedWhileLifting;
}

}  // namespace clearbag::trials

#include "clearbag/pipeline/grasp_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::pipeline {

using control::AbortReason;
using control::ExecutorPhase;

const char* to_string(PipelinePhase p) {
  switch (p) {
    case PipelinePhase::kIdle:
      return "idle";
    case PipelinePhase::kPerceiving:
      return "perceiving";
    case PipelinePhase::kExecuting:
      return "executing";
    case PipelinePhase::kFinished:
      return "finished";
  }
  return "unknown";
}

const char* to_string(PipelineResult r) {
  switch (r) {
    case PipelineResult::kRunning:
      return "running";
    case PipelineResult::kGraspDone:
      return "grasp_done";
    case PipelineResult::kNoGraspFound:
      return "no_grasp_found";
    case PipelineResult::kAborted:
      return "aborted";
  }
  return "unknown";
}

void ReachabilityConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("ReachabilityConfig." + what); };
  if (min_cluster_size < 1)
    bad("min_cluster_size: expected >= 1, got " + std::to_string(min_cluster_size));
  if (!(object_width_m >= 0) || !std::isfinite(object_width_m) || object_width_m > 0.042)
    bad("object_width_m: expected [0, 0.042] m, got " + std::to_string(object_width_m));
  if (!(min_move_duration_s >= 0) || !std::isfinite(min_move_duration_s))
    bad("min_move_duration_s: expected a finite value >= 0 s, got " +
        std::to_string(min_move_duration_s));
}

void PipelineConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("PipelineConfig." + what); };
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz) || frame_rate_hz > 1000)
    bad("frame_rate_hz: expected (0, 1000] Hz, got " + std::to_string(frame_rate_hz));
  if (!(max_perceive_s > 0) || !std::isfinite(max_perceive_s))
    bad("max_perceive_s: expected a finite value > 0 s, got " + std::to_string(max_perceive_s));
  if (!(max_execute_s > 0) || !std::isfinite(max_execute_s))
    bad("max_execute_s: expected a finite value > 0 s, got " + std::to_string(max_execute_s));
  denoiser.validate();
  executor.validate();
  reachability.validate();
}

GraspPipeline::GraspPipeline(const control::ArmModel& model, const PipelineConfig& config)
    : model_(model),
      config_((config.validate(), config)),
      denoiser_(config.denoiser),
      executor_(model, config.executor) {}

void GraspPipeline::start(double t_s) {
  denoiser_.reset();
  perception_ = Perception{};
  outcome_ = PipelineOutcome{};
  outcome_.execution.transitions.reserve(16);
  t_first_frame_s_.reset();
  t_last_frame_s_ = t_start_s_ = t_last_s_ = t_s;
  last_gripper_ = GripperCommand{config_.executor.open_opening_m, config_.executor.close_force_n};
  phase_ = PipelinePhase::kPerceiving;
  perception_over_ = false;
}

void GraspPipeline::start_with_grasp(const GraspPose& grasp, double t_s) {
  start(t_s);
  perception_over_ = true;
  Choice c;
  c.grasp = grasp;
  outcome_.choice = c;
}

bool GraspPipeline::frame_due(double t_s) const {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return false;
  if (!t_first_frame_s_) return true;
  // A fixed grid from the first frame (a frame comes at the first cycle at or after it).
  return t_s + 1e-9 >=
         *t_first_frame_s_ + static_cast<double>(perception_.frames) / config_.frame_rate_hz;
}

void GraspPipeline::note_frame(double stamp_s) {
  if (!t_first_frame_s_) t_first_frame_s_ = stamp_s;
  t_last_frame_s_ = stamp_s;
  ++perception_.frames;
}

void GraspPipeline::add_frame(const RgbdFrame& frame, GraspPlanner& planner) {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  const auto w0 = std::chrono::steady_clock::now();
  PlanResult plan = planner.plan(frame);
  perception_.planner_wall_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  add_plan(frame, std::move(plan));
}

void GraspPipeline::add_plan(const RgbdFrame& frame, PlanResult plan) {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  if (plan.found()) {
    if (!plan.proposals.front().pose) map_proposals_to_world(frame, plan.proposals);
    GraspProposal best = plan.proposals.front();
    best.stamp_s = frame.stamp_s;
    add_proposal(best);
  } else {
    add_no_grasp(plan.no_grasp_reason.empty() ? "unknown" : plan.no_grasp_reason, frame.stamp_s);
  }
  perception_.last_frame = frame;
  perception_.last_plan = std::move(plan);
}

void GraspPipeline::add_proposal(const GraspProposal& best) {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  note_frame(best.stamp_s);
  if (!best.pose) {
    ++perception_.no_grasp_reasons["not_mappable"];
    return;
  }
  ++perception_.frames_with_grasp;
  if (denoiser_.add(*best.pose, best.stamp_s).decided_now) {
    perception_over_ = true;
    perception_.decision = denoiser_.decision();
    perception_.decide_time_s = best.stamp_s - *t_first_frame_s_;
    perception_.clusters = denoiser_.clusters();
    perception_.window = denoiser_.window();
  }
}

void GraspPipeline::add_no_grasp(const std::string& reason, double stamp_s) {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  note_frame(stamp_s);
  ++perception_.no_grasp_reasons[reason.empty() ? "unknown" : reason];
}

void GraspPipeline::check_perception_time(double t_s) {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  const double t0 = t_first_frame_s_ ? *t_first_frame_s_ : t_start_s_;
  if (t_s - t0 > config_.max_perceive_s + 1e-9) end_perception();
}

void GraspPipeline::end_perception() {
  if (phase_ != PipelinePhase::kPerceiving || perception_over_) return;
  perception_over_ = true;
  if (denoiser_.size() > 0) {
    perception_.decision = denoiser_.decide_now(t_last_frame_s_);
    if (perception_.decision && t_first_frame_s_)
      perception_.decide_time_s = t_last_frame_s_ - *t_first_frame_s_;
  }
  perception_.clusters = denoiser_.clusters();
  perception_.window = denoiser_.window();
}

ReachabilityTry dry_run(const control::ArmModel& model, const PipelineConfig& config,
                        const JointVector& q_start, const GraspPose& grasp, int cluster_size) {
  control::KinematicRobotConfig kc;
  kc.object_width_m = config.reachability.object_width_m;
  control::KinematicRobot robot(model, q_start, kc);
  control::ExecutorConfig ec = config.executor;
  ec.move_duration_s = std::max(ec.move_duration_s, config.reachability.min_move_duration_s);
  control::GraspExecutor executor(model, ec);
  const control::ExecutionResult r =
      control::run_grasp(robot, executor, grasp, config.max_execute_s);
  return {grasp, cluster_size, r.success ? AbortReason::kNone : r.abort, r.abort_reason};
}

namespace {
bool same_pose(const GraspPose& a, const GraspPose& b) {
  return (a.p_WG - b.p_WG).norm() < 1e-9 && a.theta_rad == b.theta_rad;
}
}  // namespace

const Choice& GraspPipeline::choose(const JointVector& q_start_rad) {
  if (outcome_.choice) return *outcome_.choice;
  if (!perception_.decision) throw InputError("GraspPipeline::choose: no decision to choose from");
  const control::GraspCluster& decided = perception_.decision->cluster;
  Choice c;
  c.grasp = decided.pose;
  if (config_.reachability.enabled) {
    const auto w0 = std::chrono::steady_clock::now();
    c.tried.push_back(dry_run(model_, config_, q_start_rad, decided.pose, decided.size));
    if (c.tried.back().abort != AbortReason::kNone) {
      for (const control::GraspCluster& k : perception_.clusters) {
        if (k.size < config_.reachability.min_cluster_size) break;  // biggest first
        if (same_pose(k.pose, decided.pose)) continue;              // the decision itself
        c.tried.push_back(dry_run(model_, config_, q_start_rad, k.pose, k.size));
        if (c.tried.back().abort == AbortReason::kNone) {
          c.grasp = k.pose;
          c.replaced = true;
          break;
        }
      }
    }
    c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  }
  outcome_.choice = std::move(c);
  return *outcome_.choice;
}

void GraspPipeline::begin_execution(double t_s) {
  executor_.start(outcome_.choice->grasp, t_s);
  t_execute_s_ = t_s;
  phase_ = PipelinePhase::kExecuting;
}

void GraspPipeline::finish(PipelineResult result, double t_s) {
  outcome_.result = result;
  control::ExecutionResult& e = outcome_.execution;
  if (phase_ == PipelinePhase::kExecuting) {
    e.final_phase = executor_.finished() ? executor_.phase() : ExecutorPhase::kAborted;
    const auto& log = executor_.transitions();
    e.transitions.insert(e.transitions.begin(), log.begin(), log.end());
    if (executor_.finished()) {
      e.abort = executor_.abort();
      e.abort_reason = executor_.abort_reason();
    }
    e.success = e.final_phase == ExecutorPhase::kDone;
    e.duration_s = t_s - t_execute_s_;
  }
  outcome_.abort = e.abort;
  phase_ = PipelinePhase::kFinished;
}

void GraspPipeline::robot_stopped(double t_s) {
  if (phase_ == PipelinePhase::kFinished || phase_ == PipelinePhase::kIdle) return;
  control::ExecutionResult& e = outcome_.execution;
  e.abort = AbortReason::kRobotStopped;
  e.abort_reason = control::abort_message(e.abort);
  if (phase_ == PipelinePhase::kExecuting)
    e.transitions.push_back(
        {t_s, executor_.phase(), ExecutorPhase::kAborted, e.abort_reason, e.abort});
  finish(PipelineResult::kAborted, t_s);
}

PipelineCommand GraspPipeline::step(const JointState& state) noexcept {
  PipelineCommand cmd;
  const double t = state.stamp_s;
  t_last_s_ = t;
  if (phase_ == PipelinePhase::kPerceiving) {
    check_perception_time(t);
    if (perception_over_ && !outcome_.choice && !perception_.decision) {
      finish(PipelineResult::kNoGraspFound, t);
    } else if (perception_over_) {
      try {
        choose(state.q_rad);  // the cycle of the decision: dry runs from the measured state
      } catch (...) {         // out of memory: execute the decision as it is
        Choice c;
        c.grasp = perception_.decision->cluster.pose;
        outcome_.choice = c;
      }
      begin_execution(t);
    }
  }
  if (phase_ == PipelinePhase::kExecuting) {
    control::ExecutionResult& e = outcome_.execution;
    if (t - t_execute_s_ > config_.max_execute_s) {
      e.abort = AbortReason::kRunTimeLimit;
      e.abort_reason =
          control::abort_message(e.abort, std::to_string(config_.max_execute_s) + " s");
      e.transitions.push_back(
          {t, executor_.phase(), ExecutorPhase::kAborted, e.abort_reason, e.abort});
      finish(PipelineResult::kAborted, t);
    } else {
      cmd.executor = executor_.update(state, t);
      cmd.executing = true;
      ++e.status_counts[static_cast<int>(cmd.executor.control_status)];
      ++e.cycles;
      e.max_joint_speed_ratio = std::max(e.max_joint_speed_ratio, cmd.executor.speed_ratio);
      cmd.qdot_rad_s = cmd.executor.qdot_rad_s;
      last_gripper_ = cmd.gripper = cmd.executor.gripper;
      if (cmd.executor.finished)
        finish(executor_.phase() == ExecutorPhase::kDone ? PipelineResult::kGraspDone
                                                         : PipelineResult::kAborted,
               t);
      cmd.phase = phase_;
      cmd.finished = finished();
      return cmd;
    }
  }
  // Perceiving (the arm holds still, gripper open) or finished (still, the gripper as it was).
  cmd.qdot_rad_s.setZero();
  cmd.gripper = last_gripper_;
  cmd.phase = phase_;
  cmd.finished = finished();
  return cmd;
}

const PipelineOutcome& run_pipeline(GraspPipeline& p, Robot& robot, Camera* camera,
                                    GraspPlanner* planner, const PipelineObservers& observers,
                                    bool restart, RunUntil until) {
  p.set_control_period(robot.control_period_s());
  JointState s = robot.read_state();
  if (restart) p.start(s.stamp_s);
  for (;;) {
    if (camera && planner && p.frame_due(s.stamp_s)) {
      std::optional<RgbdFrame> frame = camera->next_frame();
      if (!frame) {
        p.end_perception();
      } else {
        p.add_frame(*frame, *planner);
        if (observers.frame) observers.frame(*frame, p.perception().last_plan);
      }
    } else if (!camera && p.phase() == PipelinePhase::kPerceiving && !p.decided()) {
      p.end_perception();
    }
    if (until == RunUntil::kDecided) {
      p.check_perception_time(s.stamp_s);
      if (p.phase() == PipelinePhase::kPerceiving && p.perception_over()) break;
    }
    const PipelineCommand cmd = p.step(s);
    robot.command_joint_velocity(cmd.qdot_rad_s);
    robot.command_gripper(cmd.gripper);
    if (cmd.executing && observers.execute_cycle) observers.execute_cycle(cmd.executor, s);
    if (cmd.finished) break;
    if (!robot.wait_for_next_cycle()) {
      p.robot_stopped(robot.read_state().stamp_s);
      break;
    }
    s = robot.read_state();
  }
  return p.outcome();
}

void perceive_without_robot(GraspPipeline& p, Camera& camera, GraspPlanner& planner,
                            const PipelineObservers& observers) {
  bool started = false;
  double t_first = 0.0;
  for (;;) {
    std::optional<RgbdFrame> frame = camera.next_frame();
    if (!frame) break;
    if (!started) {
      p.start(frame->stamp_s);
      started = true;
      t_first = frame->stamp_s;
    }
    if (frame->stamp_s - t_first > p.config().max_perceive_s + 1e-9) break;
    p.add_frame(*frame, planner);
    if (observers.frame) observers.frame(*frame, p.perception().last_plan);
    if (p.decided()) return;
  }
  if (!started) p.start(0.0);
  p.end_perception();
}

}  // namespace clearbag::pipeline

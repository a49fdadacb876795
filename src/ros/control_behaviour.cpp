#include "clearbag/ros/control_behaviour.hpp"

namespace clearbag::ros {

GraspBehaviour::GraspBehaviour(const control::ArmModel& model, const control::DenoiserConfig& denoiser,
                               const control::ExecutorConfig& executor,
                               const control::HomingController& homing, bool sim_trial_timing)
    : home_(homing),
      sim_trial_timing_(sim_trial_timing),
      denoiser_(denoiser),
      executor_(model, executor) {}

std::string GraspBehaviour::phase_name() const {
  switch (phase_) {
    case Phase::kHoming: return "homing";
    case Phase::kCollecting: return "collecting";
    case Phase::kExecuting:
    case Phase::kFinished: return control::to_string(executor_.phase());
  }
  return "";
}

JointVector GraspBehaviour::step(const JointState& state, const std::optional<GraspProposal>& target,
                                 double dt_s, Robot& robot) {
  t_s_ = sim_trial_timing_ ? state.stamp_s : t_s_ + dt_s;
  if (!period_set_) period_set_ = executor_.set_control_period(dt_s);
  switch (phase_) {
    case Phase::kHoming:
      if (!sim_trial_timing_ && !home_.homing().at_home(state.q_rad))
        return home_.step(state, target, dt_s, robot);
      phase_ = Phase::kCollecting;
      [[fallthrough]];
    case Phase::kCollecting: {
      if (target && target->pose && target->stamp_s > last_proposal_stamp_s_) {
        last_proposal_stamp_s_ = target->stamp_s;
        const control::DenoiseUpdate u = denoiser_.add(*target);
        if (u.decided) {
          // The executor's first cycle is this one, as in trials::perceive + execute.
          executor_.start(denoiser_.decision()->cluster.pose, t_s_);
          phase_ = Phase::kExecuting;
        }
      }
      if (phase_ == Phase::kCollecting)  // hold at home while the camera runs
        return sim_trial_timing_ ? JointVector::Zero() : home_.step(state, target, dt_s, robot);
      [[fallthrough]];
    }
    case Phase::kExecuting: {
      const control::ExecutorCommand cmd = executor_.update(state, t_s_);
      robot.command_gripper(cmd.gripper);
      if (cmd.finished) phase_ = Phase::kFinished;
      return cmd.qdot_rad_s;
    }
    case Phase::kFinished:
      return JointVector::Zero();
  }
  return JointVector::Zero();
}

}  // namespace clearbag::ros

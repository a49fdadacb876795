#include "clearbag/ros/control_behaviour.hpp"

namespace clearbag::ros {

PipelineBehaviour::PipelineBehaviour(const control::ArmModel& model,
                                     const pipeline::PipelineConfig& config,
                                     const control::HomingController& homing)
    : home_(homing), pipeline_(model, config) {}

std::string PipelineBehaviour::phase_name() const {
  using pipeline::PipelinePhase;
  if (homing_) return "homing";
  switch (pipeline_.phase()) {
    case PipelinePhase::kIdle:
    case PipelinePhase::kPerceiving:
      return pipeline::to_string(PipelinePhase::kPerceiving);
    case PipelinePhase::kExecuting:
      return control::to_string(pipeline_.executor().phase());
    case PipelinePhase::kFinished:
      if (pipeline_.outcome().result == pipeline::PipelineResult::kNoGraspFound)
        return pipeline::to_string(pipeline::PipelineResult::kNoGraspFound);
      return pipeline_.outcome().result == pipeline::PipelineResult::kGraspDone ? "done"
                                                                                : "aborted";
  }
  return "";
}

JointVector PipelineBehaviour::step(const JointState& state,
                                    const std::vector<ProposalSet>& arrived, double dt_s,
                                    Robot& robot) {
  if (homing_) {
    if (!home_.homing().at_home(state.q_rad)) return home_.step(state, arrived, dt_s, robot);
    homing_ = false;
    pipeline_.set_control_period(dt_s);
    pipeline_.start(state.stamp_s);
  }
  for (const ProposalSet& p : arrived) {
    if (p.best)
      pipeline_.add_proposal(*p.best);
    else
      pipeline_.add_no_grasp(p.no_grasp_reason, p.stamp_s);
  }
  const pipeline::PipelineCommand cmd = pipeline_.step(state);
  robot.command_gripper(cmd.gripper);
  return cmd.qdot_rad_s;
}

void PipelineBehaviour::robot_stopped(double t_s) {
  if (!homing_ && !pipeline_.finished()) pipeline_.robot_stopped(t_s);
}

}  // namespace clearbag::ros

#pragma once
/// What clearbag_control_node runs each command cycle once started: a behaviour that turns the
/// newest joint state and the proposals that arrived since the last cycle into a joint velocity
/// command. The node wraps it with the start signal, the RosRobot's steady command thread and the
/// command guard.

#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/homing.hpp"
#include "clearbag/core/grasp.hpp"
#include "clearbag/core/robot.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"

namespace clearbag::ros {

/// One proposals message as the node received it: the frame's best proposal (validated), or why
/// the planner found none.
struct ProposalSet {
  double stamp_s = 0.0;               ///< the frame's stamp [s]
  std::optional<GraspProposal> best;  ///< empty: no grasp in this frame
  std::string no_grasp_reason;        ///< the planner's, when best is empty
};

class ControlBehaviour {
 public:
  virtual ~ControlBehaviour() = default;
  /// Joint velocities [rad/s] for this cycle. arrived: the proposals messages since the last
  /// cycle, oldest first. The robot is passed for gripper commands. Must not block.
  virtual JointVector step(const JointState& state, const std::vector<ProposalSet>& arrived,
                           double dt_s, Robot& robot) = 0;
  virtual std::string name() const = 0;
};

/// Moves every joint to the homing controller's q_home and holds there, through its limits
/// (control::HomingController: speed ratio, joint limits, floor). It ignores grasp proposals: it is
/// the start-up move of a trial and the behaviour the node runs while no grasp is wanted.
class HomeBehaviour final : public ControlBehaviour {
 public:
  explicit HomeBehaviour(const control::HomingController& homing) : homing_(homing) {}
  JointVector step(const JointState& state, const std::vector<ProposalSet>&, double dt_s,
                   Robot&) override {
    homing_.set_period_s(dt_s);
    return homing_.step(state.q_rad);
  }
  std::string name() const override { return "home"; }
  const control::HomingController& homing() const { return homing_; }

 private:
  control::HomingController homing_;
};

/// The grasp: home through the homing controller (its speed ratio, joint limits and floor) until
/// at_home, then one run of the grasp pipeline (pipeline/grasp_pipeline.hpp) on the proposals from
/// the vision node, on the joint states' stamps, then hold still. One grasp per start signal. A
/// thin adapter: everything that decides the grasp is the pipeline's, as in the in-process
/// simulation and on the kinematic robot.
class PipelineBehaviour final : public ControlBehaviour {
 public:
  /// Throws ConfigError for a bad pipeline config.
  PipelineBehaviour(const control::ArmModel& model, const pipeline::PipelineConfig& config,
                    const control::HomingController& homing);

  JointVector step(const JointState& state, const std::vector<ProposalSet>& arrived, double dt_s,
                   Robot& robot) override;
  std::string name() const override { return "grasp"; }

  /// The robot stopped taking commands at t_s [s] (a guard stop): the pipeline's run ends,
  /// aborted (control::AbortReason::kRobotStopped), unless it has finished already.
  void robot_stopped(double t_s);

  bool homing() const { return homing_; }
  /// For people: "homing", "perceiving", the executor's phase while executing ("pre_grasp", ...,
  /// "done", "aborted"), "no_grasp_found".
  std::string phase_name() const;
  const pipeline::GraspPipeline& pipeline() const { return pipeline_; }
  const control::HomingController& homing_controller() const { return home_.homing(); }

 private:
  HomeBehaviour home_;
  pipeline::GraspPipeline pipeline_;
  bool homing_ = true;
};

}  // namespace clearbag::ros

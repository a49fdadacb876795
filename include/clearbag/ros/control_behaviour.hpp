#pragma once
/// What clearbag_control_node runs each command cycle once started: a behaviour that turns the
/// newest joint state and the proposals that arrived since the last cycle into a joint velocity
/// command. The node wraps it with the start signal, the RosRobot's steady command thread and the
/// command guard.

#include <optional>
#include <string>
#include <vector>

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

/// Moves every joint to q_home with a proportional law, qdot = gain (q_home - q), and holds there
/// (the guard clamps the speed). It ignores grasp proposals: it is the start-up move of a trial and
/// the behaviour the node runs while no grasp is wanted.
class HomeBehaviour final : public ControlBehaviour {
 public:
  HomeBehaviour(const JointVector& q_home_rad, double gain_1_s)
      : q_home_(q_home_rad), gain_(gain_1_s) {}
  JointVector step(const JointState& state, const std::vector<ProposalSet>&, double,
                   Robot&) override {
    return gain_ * (q_home_ - state.q_rad);
  }
  std::string name() const override { return "home"; }

 private:
  JointVector q_home_;
  double gain_;
};

/// The grasp: home (while farther than home_tolerance_rad from q_home), then one run of the grasp
/// pipeline (pipeline/grasp_pipeline.hpp) on the proposals from the vision node, on the joint
/// states' stamps, then hold still. One grasp per start signal. A thin adapter: everything that
/// decides the grasp is the pipeline's, as in the in-process simulation and on the kinematic robot.
class PipelineBehaviour final : public ControlBehaviour {
 public:
  /// Throws ConfigError for a bad pipeline config.
  PipelineBehaviour(const control::ArmModel& model, const pipeline::PipelineConfig& config,
                    const JointVector& q_home_rad, double home_gain_1_s,
                    double home_tolerance_rad = 0.02);

  JointVector step(const JointState& state, const std::vector<ProposalSet>& arrived, double dt_s,
                   Robot& robot) override;
  std::string name() const override { return "grasp"; }

  bool homing() const { return homing_; }
  /// For people: "homing", "perceiving", the executor's phase while executing ("pre_grasp", ...,
  /// "done", "aborted"), "no_grasp_found".
  std::string phase_name() const;
  const pipeline::GraspPipeline& pipeline() const { return pipeline_; }

 private:
  HomeBehaviour home_;
  JointVector q_home_;
  double home_tolerance_rad_;
  pipeline::GraspPipeline pipeline_;
  bool homing_ = true;
};

}  // namespace clearbag::ros

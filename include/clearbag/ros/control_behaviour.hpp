#pragma once
/// What clearbag_control_node runs each command cycle once started: a behaviour that turns the
/// newest joint state and grasp target into a joint velocity command. The node wraps it with the
/// start signal, the RosRobot's steady command thread and the command guard.

#include <optional>
#include <string>

#include "clearbag/core/grasp.hpp"
#include "clearbag/core/robot.hpp"

namespace clearbag::ros {

class ControlBehaviour {
 public:
  virtual ~ControlBehaviour() = default;
  /// Joint velocities [rad/s] for this cycle. target: the newest fresh grasp proposal with a pose
  /// in W, if any. The robot is passed for gripper commands. Must not block.
  virtual JointVector step(const JointState& state, const std::optional<GraspProposal>& target,
                           double dt_s, Robot& robot) = 0;
  virtual std::string name() const = 0;
};

/// Moves every joint to q_home with a proportional law, qdot = gain (q_home - q), and holds there
/// (the guard clamps the speed). It ignores grasp targets: it is the start-up move of a trial and
/// the behaviour the node runs while the grasp executor is not linked in.
class HomeBehaviour final : public ControlBehaviour {
 public:
  HomeBehaviour(const JointVector& q_home_rad, double gain_1_s) : q_home_(q_home_rad), gain_(gain_1_s) {}
  JointVector step(const JointState& state, const std::optional<GraspProposal>&, double, Robot&) override {
    return gain_ * (q_home_ - state.q_rad);
  }
  std::string name() const override { return "home"; }

 private:
  JointVector q_home_;
  double gain_;
};

}  // namespace clearbag::ros

#pragma once
/// What clearbag_control_node runs each command cycle once started: a behaviour that turns the
/// newest joint state and grasp target into a joint velocity command. The node wraps it with the
/// start signal, the RosRobot's steady command thread and the command guard.

#include <optional>
#include <string>

#include "clearbag/control/homing.hpp"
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

/// Moves every joint to the homing controller's q_home and holds there, through its limits
/// (control::HomingController: speed ratio, joint limits, floor). It ignores grasp targets: it is
/// the start-up move of a trial and the behaviour the node runs while the grasp executor is not
/// linked in.
class HomeBehaviour final : public ControlBehaviour {
 public:
  explicit HomeBehaviour(const control::HomingController& homing) : homing_(homing) {}
  JointVector step(const JointState& state, const std::optional<GraspProposal>&, double dt_s,
                   Robot&) override {
    homing_.set_period_s(dt_s);
    return homing_.step(state.q_rad);
  }
  std::string name() const override { return "home"; }
  const control::HomingController& homing() const { return homing_; }

 private:
  control::HomingController homing_;
};

}  // namespace clearbag::ros

#include <memory>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematics.hpp"

namespace clearbag::ros {

/// The paper's loop on the real robot: home, then collect the vision node's best proposals into
/// the de-noiser (module control) until it decides, then run the grasp executor (open, pre-grasp,
/// descend, close, lift, hold) on the decided grasp, then hold still. One grasp per start signal.
class GraspBehaviour final : public ControlBehaviour {
 public:
  enum class Phase { kHoming, kCollecting, kExecuting, kFinished };

  /// Throws ConfigError for a bad denoiser or executor config. sim_trial_timing: as
  /// trials::perceive + execute (the lock-step simulation): the arm waits where it is with zero
  /// velocity while the de-noiser collects (no homing move), and the executor's time is the joint
  /// state's stamp rather than the sum of the cycles' dt_s.
  GraspBehaviour(const control::ArmModel& model, const control::DenoiserConfig& denoiser,
                 const control::ExecutorConfig& executor, const control::HomingController& homing,
                 bool sim_trial_timing = false);

  JointVector step(const JointState& state, const std::optional<GraspProposal>& target, double dt_s,
                   Robot& robot) override;
  std::string name() const override { return "grasp"; }

  Phase phase() const { return phase_; }
  /// "homing", "collecting", "pre_grasp" ... (the executor's phase while executing), "done" / "aborted".
  std::string phase_name() const;
  const control::GraspExecutor& executor() const { return executor_; }
  const control::Denoiser& denoiser() const { return denoiser_; }

 private:
  HomeBehaviour home_;
  // As `clearbag sim trial` (lock-step): no homing move, zero velocity while collecting, and the
  // executor on the joint states' stamps instead of the count of cycles.
  bool sim_trial_timing_;
  control::Denoiser denoiser_;
  control::GraspExecutor executor_;
  Phase phase_ = Phase::kHoming;
  double t_s_ = 0.0;
  double last_proposal_stamp_s_ = -1.0;
  bool period_set_ = false;
};

}  // namespace clearbag::ros

#pragma once
/// The simulated Sawyer behind the Robot interface: joint velocity commands go to the World's
/// velocity servos, each wait_for_next_cycle() advances the physics by one control period.

#include <functional>

#include "clearbag/core/robot.hpp"
#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

/// The simulated Sawyer as a Robot: joint velocities and gripper commands in, joint states out,
/// one control cycle of physics steps per wait_for_next_cycle().
class MujocoRobot final : public Robot {
 public:
  /// world: not owned, must outlive the robot. control_period_s: a multiple of the physics step
  /// (rounded), default 5 ms (200 Hz). max_time_s: wait_for_next_cycle() returns false past it.
  explicit MujocoRobot(World& world, double control_period_s = 0.005, double max_time_s = 1e9);

  JointState read_state() override { return world_.joint_state(); }
  void command_joint_velocity(const JointVector& qdot_rad_s) override {
    world_.command_joint_velocity(qdot_rad_s);
  }
  void command_gripper(const GripperCommand& command) override { world_.command_gripper(command); }
  /// Steps the physics for one period; false when the world went unstable or time is up.
  bool wait_for_next_cycle() override;
  double control_period_s() const override { return steps_per_cycle_ * world_.timestep_s(); }
  std::string name() const override { return "mujoco"; }

  /// Called after every cycle (for cameras on a schedule, recorders).
  void set_cycle_callback(std::function<void()> fn) { on_cycle_ = std::move(fn); }

 private:
  World& world_;
  int steps_per_cycle_;
  double max_time_s_;
  std::function<void()> on_cycle_;
};

}  // namespace clearbag::sim

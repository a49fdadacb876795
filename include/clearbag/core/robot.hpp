#pragma once
/// The robot interface: where a real or simulated arm plugs in.
///
/// A robot reads joint state and takes joint velocity and gripper commands, one control cycle at a
/// time. The kinematic robot (control), the MuJoCo arm (sim) and the Sawyer through ROS (ros) all
/// implement it; the executor and controller never know which one they drive. Units: rad, rad/s,
/// m, N, s.

#include <Eigen/Core>
#include <string>

namespace clearbag {

inline constexpr int kArmDof = 7;
using JointVector = Eigen::Matrix<double, kArmDof, 1>;

/// What the robot reports each cycle.
struct JointState {
  double stamp_s = 0.0;                          ///< time of the reading [s]
  JointVector q_rad = JointVector::Zero();       ///< joint positions right_j0..right_j6 [rad]
  JointVector qdot_rad_s = JointVector::Zero();  ///< joint velocities [rad/s]
  double gripper_opening_m = 0.0;                ///< distance between the fingertip faces [m]
  double gripper_force_n = 0.0;  ///< squeeze force the fingers feel [N] (0 where unknown)
};

/// A parallel-gripper command: move the fingers to an opening, pushing with at most max_force.
struct GripperCommand {
  double opening_m = 0.042;   ///< target distance between the fingertip faces [m], 0 = closed
  double max_force_n = 10.0;  ///< force limit while closing [N]
};

/// A robot driven by joint velocities.
class Robot {
 public:
  virtual ~Robot() = default;
  /// Latest joint state.
  virtual JointState read_state() = 0;
  /// Commands joint velocities [rad/s] for the next cycle. Callers guarantee finite values within
  /// the joint velocity limits; implementations may clamp again.
  virtual void command_joint_velocity(const JointVector& qdot_rad_s) = 0;
  /// Commands the gripper.
  virtual void command_gripper(const GripperCommand& command) = 0;
  /// Waits until the next control cycle: a simulated robot advances its clock, a real one sleeps.
  /// Returns false when the robot can take no more commands (shut down, stopped, episode over).
  virtual bool wait_for_next_cycle() = 0;
  /// Period of the control cycle [s].
  virtual double control_period_s() const = 0;
  /// A short name for logs ("kinematic", "mujoco", "sawyer-ros").
  virtual std::string name() const = 0;
};

}  // namespace clearbag

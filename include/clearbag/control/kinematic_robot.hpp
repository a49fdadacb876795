#pragma once
/// A kinematic robot: integrates commanded joint velocities at the control rate. The first Robot
/// clearbag runs on (offline tests, `clearbag track`); no dynamics, no contact.
///
/// Optional realism: a command delay of N cycles, Gaussian noise on the executed velocities and on
/// the reported joint angles (seeded, reproducible), and a gripper whose opening moves toward the
/// command at a fixed speed and stops on an object of a given width, where it reports the force
/// limit as its squeeze force.

#include <cstdint>
#include <deque>
#include <optional>
#include <random>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/robot.hpp"

namespace clearbag::control {

/// Settings of the kinematic robot. validate() names the bad field.
struct KinematicRobotConfig {
  double period_s = 0.005;  ///< control period [s] (200 Hz, the paper's loop)
  int delay_cycles = 0;     ///< a command takes effect this many cycles later (0..1000)
  double velocity_noise_rad_s =
      0.0;                          ///< std of additive noise on executed joint velocities [rad/s]
  double position_noise_rad = 0.0;  ///< std of additive noise on reported joint angles [rad]
  std::uint64_t seed = 1;           ///< noise seed
  double gripper_speed_m_s = 0.05;  ///< finger opening rate [m/s]
  double gripper_max_opening_m = 0.042;  ///< stroke [m] (Rethink electric gripper: 0..42 mm)
  /// Width of an object between the fingers [m]; the fingers stop there and squeeze. Unset:
  /// nothing.
  std::optional<double> object_width_m;
  double max_time_s = 1e9;  ///< wait_for_next_cycle() returns false after this simulated time [s]
  void validate() const;
};

/// Integrates q += qdot * period (clamped to the joint position and velocity limits of the model).
class KinematicRobot final : public clearbag::Robot {
 public:
  /// Starts at q0 [rad], gripper fully open. Validates config (throws ConfigError).
  KinematicRobot(const ArmModel& model, const JointVector& q0,
                 const KinematicRobotConfig& config = {});

  JointState read_state() override;
  void command_joint_velocity(const JointVector& qdot_rad_s) override;
  void command_gripper(const GripperCommand& command) override;
  bool wait_for_next_cycle() override;
  double control_period_s() const override { return config_.period_s; }
  std::string name() const override { return "kinematic"; }

  /// True joint angles (without reading noise) [rad].
  const JointVector& q_true() const { return q_; }
  double time_s() const { return t_; }
  /// Puts an object between the fingers (or removes it): for executor tests.
  void set_object_width(std::optional<double> width_m) { config_.object_width_m = width_m; }

 private:
  ArmModel model_;
  KinematicRobotConfig config_;
  JointVector q_, qdot_ = JointVector::Zero();
  std::deque<JointVector> pending_;  ///< commands in flight (delay)
  JointVector latest_command_ = JointVector::Zero();
  GripperCommand gripper_command_;
  double opening_m_, force_n_ = 0.0, t_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace clearbag::control

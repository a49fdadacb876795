#pragma once
/// The move to a home pose in joint space, through the same limits the PD controller applies:
///
///   qdot = gain (q_home - q), then
///   1. a joint that would pass (limit - margin) within one period stops at it;
///   2. the whole vector is scaled so that no |qdot_i| exceeds speed_ratio x limit_i (direction
///      kept, limit_i = min(controller limit, Sawyer limit) as in PdController);
///   3. the tool point E never goes below the floor: the step is scaled down so that E at
///      q + qdot period stays above floor_z_m (and never further down once below it).
///
/// Intera's move_to_neutral moves at a speed ratio of 0.3; so does this by default. step() never
/// throws and never returns a non-finite command.

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/pd_controller.hpp"

namespace clearbag::control {

/// Settings of the homing move. validate() names the bad field.
struct HomingConfig {
  double gain_1_s = 1.0;        ///< proportional gain [1/s] (> 0)
  double speed_ratio = 0.3;     ///< share of each joint's velocity limit, (0, 1]
  double tolerance_rad = 0.02;  ///< home when every joint is this close [rad] (> 0)
  void validate() const;
};

class HomingController {
 public:
  /// controller: its velocity limits, joint margin, floor and period. Throws ConfigError.
  HomingController(const ArmModel& model, const JointVector& q_home_rad,
                   const HomingConfig& config = {}, const ControllerConfig& controller = {});
  /// The command for measured angles q [rad]; zero for a non-finite q.
  JointVector step(const JointVector& q_rad) noexcept;
  /// True when every joint is within tolerance_rad of home.
  bool at_home(const JointVector& q_rad) const;
  /// Effective bound on |qdot_i| [rad/s]: speed_ratio x the velocity limits.
  const JointVector& max_velocity_rad_s() const { return vmax_; }
  const JointVector& q_home() const { return q_home_; }
  void set_period_s(double period_s) noexcept;

 private:
  ArmModel model_;
  JointVector q_home_;
  HomingConfig config_;
  ControllerConfig controller_;
  JointVector vmax_;
  KinematicsWorkspace ws_;
};

}  // namespace clearbag::control

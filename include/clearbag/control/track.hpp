#pragma once
/// Closed-loop tracking of one goal on the kinematic robot: what `clearbag track` runs.
///
/// From the start pose (the Sawyer's neutral by default) a cubic + SO(3) trajectory to the goal over
/// duration_s, tracked by the PD controller at rate_hz, then up to settle_s more for the error to
/// drop below the tolerances.

#include <array>
#include <string>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/pd_controller.hpp"
#include "clearbag/core/grasp.hpp"

namespace clearbag::control {

/// What to track and how.
struct TrackRequest {
  GraspPose goal;                 ///< target tool point p_WE [m] and grasp yaw [rad]
  double duration_s = 10.0;       ///< trajectory duration (paper: 10 s) [s], > 0
  double rate_hz = 200.0;         ///< control rate (paper: 200 Hz) [Hz], 10..2000
  double settle_s = 5.0;          ///< extra time after the trajectory to converge [s], >= 0
  double position_tolerance_m = 1e-3;   ///< "reached" threshold on |p - p_goal| [m]
  double angle_tolerance_rad = 0.01;    ///< "reached" threshold on the rotation angle [rad]
  ControllerConfig controller;          ///< period_s is overwritten with 1 / rate_hz
  KinematicRobotConfig robot;           ///< period_s is overwritten with 1 / rate_hz
  /// Throws InputError naming the field (NaN goal, non-positive duration, rate out of range ...).
  void validate() const;
};

/// Outcome of a tracking run.
struct TrackResult {
  bool reached = false;            ///< final errors within both tolerances
  std::string failure;             ///< why not, when !reached (unreachable goal, did not converge)
  double final_position_error_m = 0.0;  ///< |p_WE - p_goal| at the end (true joint angles) [m]
  double final_angle_error_rad = 0.0;   ///< angle between R_WE and the goal rotation [rad]
  double max_joint_speed_ratio = 0.0;   ///< max over the run and joints of |qdot_i| / limit_i
  JointVector max_abs_qdot_rad_s = JointVector::Zero();  ///< largest |qdot_i| commanded [rad/s]
  JointVector velocity_limits_rad_s = JointVector::Zero();  ///< the limits used [rad/s]
  std::array<int, kControlStatusCount> status_counts{};     ///< steps per ControlStatus
  bool any_non_finite_command = false;  ///< a command was NaN/inf (never expected)
  bool any_limit_exceeded = false;      ///< a command exceeded a velocity limit or left the position limits
  int steps = 0;
  double time_s = 0.0;                  ///< simulated time of the run [s]
  Eigen::Isometry3d X_WE_final = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WE_goal = Eigen::Isometry3d::Identity();
  JointVector q_final_rad = JointVector::Zero();
};

/// Runs the tracking loop on a KinematicRobot built from `model`, starting at q_start_rad.
/// Throws InputError if the request is invalid. An unreachable goal (beyond the reach bound or below
/// the controller's floor) returns reached = false with the reason, without running.
TrackResult track_goal(const ArmModel& model, const JointVector& q_start_rad, const TrackRequest& request);

}  // namespace clearbag::control

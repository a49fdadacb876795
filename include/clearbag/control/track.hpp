#pragma once
/// Closed-loop tracking of one goal on the kinematic robot: what `clearbag track` runs.
///
/// From the start pose (the Sawyer's neutral by default) a cubic + SO(3) trajectory to the goal
/// over duration_s, tracked by the PD controller at rate_hz, then up to settle_s more for the error
/// to drop below the tolerances.

#include <array>
#include <string>
#include <vector>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/pd_controller.hpp"
#include "clearbag/core/grasp.hpp"

namespace clearbag::control {

/// What to track and how.
struct TrackRequest {
  GraspPose goal;                      ///< target tool point p_WE [m] and grasp yaw [rad]
  double duration_s = 10.0;            ///< trajectory duration (paper: 10 s) [s], > 0
  double rate_hz = 200.0;              ///< control rate (paper: 200 Hz) [Hz], 10..2000
  double settle_s = 5.0;               ///< extra time after the trajectory to converge [s], >= 0
  double position_tolerance_m = 1e-3;  ///< "reached" threshold on |p - p_goal| [m]
  double angle_tolerance_rad = 0.01;   ///< "reached" threshold on the rotation angle [rad]
  ControllerConfig controller;         ///< period_s is overwritten with 1 / rate_hz
  KinematicRobotConfig robot;          ///< period_s is overwritten with 1 / rate_hz
  /// Throws InputError naming the field (NaN goal, non-positive duration, rate out of range ...).
  void validate() const;
};

/// Outcome of a tracking run.
struct TrackResult {
  bool reached = false;  ///< final errors within both tolerances
  std::string failure;   ///< why not, when !reached (unreachable goal, did not converge)
  double final_position_error_m = 0.0;  ///< |p_WE - p_goal| at the end (true joint angles) [m]
  double final_angle_error_rad = 0.0;   ///< angle between R_WE and the goal rotation [rad]
  double max_joint_speed_ratio = 0.0;   ///< max over the run and joints of |qdot_i| / limit_i
  double max_tracking_position_error_m = 0.0;  ///< largest |p_WE - p_d(t)| during the run [m]
  double max_tracking_angle_error_rad =
      0.0;  ///< largest angle of R_d(t)^T R_WE during the run [rad]
  JointVector max_abs_qdot_rad_s = JointVector::Zero();     ///< largest |qdot_i| commanded [rad/s]
  JointVector velocity_limits_rad_s = JointVector::Zero();  ///< the limits used [rad/s]
  std::array<int, kControlStatusCount> status_counts{};     ///< steps per ControlStatus
  bool any_non_finite_command = false;  ///< a command was NaN/inf (never expected)
  bool any_limit_exceeded =
      false;  ///< a command exceeded a velocity limit or left the position limits
  int steps = 0;
  double time_s = 0.0;  ///< simulated time of the run [s]
  Eigen::Isometry3d X_WE_final = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WE_goal = Eigen::Isometry3d::Identity();
  JointVector q_final_rad = JointVector::Zero();
};

/// Runs the tracking loop on a KinematicRobot built from `model`, starting at q_start_rad.
/// Throws InputError if the request is invalid. An unreachable goal (beyond the reach bound or
/// below the controller's floor) returns reached = false with the reason, without running.
TrackResult track_goal(const ArmModel& model, const JointVector& q_start_rad,
                       const TrackRequest& request);

/// Summary of tracking many goals (the paper's workspace by default).
struct TrackSweepResult {
  int goals = 0;                               ///< goals tried
  int reached = 0;                             ///< goals reached within the tolerances
  double worst_position_error_m = 0.0;         ///< largest final position error [m]
  double worst_angle_error_rad = 0.0;          ///< largest final angle error [rad]
  double median_position_error_m = 0.0;        ///< [m]
  double median_angle_error_rad = 0.0;         ///< [rad]
  double max_joint_speed_ratio = 0.0;          ///< over every run
  double max_tracking_position_error_m = 0.0;  ///< largest tracking error over every run [m]
  double max_tracking_angle_error_rad = 0.0;   ///< [rad]
  std::array<int, kControlStatusCount> status_counts{};  ///< summed over the runs
  bool any_non_finite_command = false;
  bool any_limit_exceeded = false;
  std::vector<std::string> failures;  ///< one line per goal not reached
};

/// Tracks n goals from q_start_rad, drawn with a fixed seed: x, y uniform in centre +-
/// half_width_m, z at centre.z for even goals and centre.z + U(0, z_span_m) for odd ones, theta
/// uniform in [0, pi). Each run uses `base` for everything but the goal.
TrackSweepResult track_sweep(const ArmModel& model, const JointVector& q_start_rad,
                             const TrackRequest& base, int n, unsigned seed,
                             const Eigen::Vector3d& centre = Eigen::Vector3d(0.545, 0.086, -0.015),
                             double half_width_m = 0.10, double z_span_m = 0.10);

}  // namespace clearbag::control

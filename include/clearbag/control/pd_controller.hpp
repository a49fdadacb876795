#pragma once
/// The workspace PD velocity controller of paper II-D-2, with the safety limits a real arm needs.
///
///   e = (e_p, e_o),  e_p = p_WE - p_d  [m],  e_o = 1/2 sum_i r_d,i x r_i  [rad, ~sin of the angle]
///   qdot = J_WE^+ (-Kp e - Kd edot + V_d),   V_d = (v_d, w_d) in W
///
/// Orientation error, sign and factor. Write the current orientation as R = exp(hat(d)) R_d, d the
/// small rotation that takes the desired frame onto the current one, in W (R R_d^T = exp(hat(d))).
/// Then r_i = r_d,i + d x r_d,i and sum_i r_d,i x r_i = sum_i (d - r_d,i (r_d,i . d)) = 3d - d =
/// 2d. Exactly, sum_i r_d,i x r_i = vee(R R_d^T - R_d R^T) = 2 sin(phi) u for R R_d^T = exp(phi
/// hat(u)). So e_o = 1/2 sum_i r_d,i x r_i = sin(phi) u: like e_p it is "current minus desired", in
/// W, and with the angular rows of J_WE the law gives w = -Kp e_o, which turns R towards R_d. The
/// paper's text (sum_i r_d,i x r_i, no 1/2) has the same sign but twice the gain on rotation; its
/// code
/// (-1/2 sum_i r_i x r_d,i) is identical to ours since a x b = -b x a. The opposite sign would
/// rotate away from R_d and diverge (tests/control/test_pd_controller.cpp checks both facts).
///
/// The original's pinv(J) = (J^T J)^-1 J^T cannot be formed for a 6x7 J (J^T J is singular);
/// clearbag uses the right pseudo-inverse J^T (J J^T + lambda^2 I)^-1 with lambda = 0 away from
/// singularities and a damping that grows as the smallest singular value of J drops below a
/// threshold (damped least squares).
///
/// Safety, in the order applied (each sets a flag in ControlOutput::flags):
///  1. non-finite input or output -> zero command, kNanRejected;
///  2. workspace floor: the commanded vertical velocity of E is limited so that E never goes below
///     floor_z_m within one period (and never further down once below it), kFloor;
///  3. damped least squares near singularities, kSlowingNearSingularity;
///  4. joint position limits: a joint that would pass (limit - margin) within one period stops at
///     it, kJointLimit;
///  5. velocity saturation: if any |qdot_i| > limit_i the whole vector is scaled by the same factor
///     (direction kept), kSaturated; limit_i = min(config limit, Sawyer limit);
///  6. a final floor check on the velocity actually commanded (J qdot), which scales the command
///  down.
/// update() never throws and never allocates.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/control/trajectory.hpp"

namespace clearbag::control {

/// What acted on a control step, from least to most severe.
enum class ControlStatus : std::uint8_t {
  kOk = 0,                  ///< plain PD law
  kSlowingNearSingularity,  ///< damped least squares was active
  kSaturated,               ///< the joint velocity vector was scaled down to the limits
  kJointLimit,              ///< a joint was stopped at its position limit
  kFloor,                   ///< motion was limited to keep E above the workspace floor
  kNanRejected,             ///< non-finite input or output: zero command
};
inline constexpr int kControlStatusCount = 6;
/// "ok", "slowing_near_singularity", "saturated", "joint_limit", "floor", "nan_rejected".
const char* to_string(ControlStatus status);
/// Bit of a status in ControlOutput::flags.
inline constexpr unsigned status_bit(ControlStatus s) { return 1u << static_cast<unsigned>(s); }

/// Gains and limits of the PD controller. Units in brackets; validate() names the bad field.
struct ControllerConfig {
  Vector6d kp =
      Vector6d::Constant(0.8);  ///< proportional gains (e_p rows [1/s], e_o rows [1/s]); paper 0.8
  Vector6d kd = Vector6d::Constant(0.4);  ///< derivative gains [-]; paper 0.4
  int derivative_window = 5;    ///< edot = mean of the last N differences of e (original: 5), 1..16
  bool use_feedforward = true;  ///< add V_d
  bool angular_feedforward = true;  ///< include V_d's angular part (the original code zeroed it)
  double period_s = 0.005;          ///< control period, used to look one step ahead [s] (200 Hz)
  /// Velocity saturation [rad/s] (the original's (2, 2, 2, 1, 1, 0.5, 0.5)); the effective limit is
  /// the smaller of this and the robot description's limit.
  JointVector velocity_limit_rad_s = (JointVector() << 2, 2, 2, 1, 1, 0.5, 0.5).finished();
  double joint_limit_margin_rad = 0.02;    ///< stop this far inside each position limit [rad]
  double singular_value_threshold = 0.04;  ///< damping starts when sigma_min(J_WE) drops below this
  double max_damping = 0.04;               ///< lambda at sigma_min = 0
  /// Lowest height of the tool point E in W [m]: the robot cell's floor (RobotCell::floor_z_m, 5
  /// mm below its grasp plane, so a grasp is reachable with room for tracking error and the
  /// fingertips never press more than a few mm into the table); apply_cell() sets it.
  double floor_z_m = RobotCell{}.floor_z_m;
  /// Throws ConfigError naming the field if a value is out of range or not finite.
  void validate() const;
};

/// One control step's result.
struct ControlOutput {
  JointVector qdot_rad_s = JointVector::Zero();  ///< command [rad/s]; finite and within limits
  ControlStatus status = ControlStatus::kOk;     ///< the most severe of `flags`
  unsigned flags = 0;                            ///< status_bit() of everything that acted
  Vector6d error = Vector6d::Zero();             ///< e = (e_p [m], e_o [rad]) before the step
  Vector6d error_rate = Vector6d::Zero();        ///< filtered edot
  double position_error_m = 0.0;                 ///< |p_WE - p_d|
  double angle_error_rad = 0.0;                  ///< angle of R_d^T R_WE, in [0, pi]
  double speed_ratio = 0.0;                      ///< max_i |qdot_i| / limit_i of the command
  double sigma_min = 0.0;                        ///< smallest singular value of J_WE
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();  ///< measured tool pose
};

/// Orientation error e_o = 1/2 sum_i r_d,i x r_i = sin(phi) u where R R_d^T = exp(phi hat(u))
/// [rad].
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_WE, const Eigen::Matrix3d& R_WE_desired);

/// Damped least-squares solve qdot = J^T (J J^T + lambda^2 I)^-1 V. Returns lambda used; writes
/// sigma_min(J). lambda = 0 when sigma_min >= threshold, else max_damping * sqrt(1 - (s/t)^2).
double damped_pseudo_inverse_solve(const Jacobian67& J, const Vector6d& V, double threshold,
                                   double max_damping, JointVector& qdot, double& sigma_min);

/// The PD controller: a const model and config, plus the derivative filter's state.
class PdController {
 public:
  /// Validates config (throws ConfigError).
  PdController(const ArmModel& model, const ControllerConfig& config = {});
  /// Clears the derivative filter (call when a new trajectory starts).
  void reset();
  /// One step: measured joint angles q [rad] at time t_s [s], desired pose and velocity. Never
  /// throws.
  ControlOutput update(const JointVector& q_rad, double t_s, const PoseSample& desired) noexcept;
  /// Sets the control period used to look one step ahead [s]; false (and no change) unless in (0,
  /// 0.1].
  bool set_period_s(double period_s) noexcept;
  /// The effective joint velocity limits [rad/s].
  const JointVector& velocity_limits() const { return limit_; }
  const ControllerConfig& config() const { return config_; }
  const ArmModel& model() const { return model_; }

 private:
  ArmModel model_;
  ControllerConfig config_;
  JointVector limit_;
  KinematicsWorkspace ws_;
  Jacobian67 J_;
  static constexpr int kHistory = 17;
  std::array<Vector6d, kHistory> e_hist_{};
  std::array<double, kHistory> t_hist_{};
  int hist_count_ = 0, hist_head_ = 0;
};

}  // namespace clearbag::control

#pragma once
/// Smooth reference trajectories for the end effector (paper II-D-2).
///
/// Position: a cubic p_d(t) = a + b t + c t^2 + d t^3 with p_d(t_i) = p_start, p_d(t_f) = p_goal
/// and zero velocity at both ends. Rotation: R_d(t) = R_e exp(hat(w(t))) with w cubic from 0 to
/// log(R_e^T R_f), zero rate at both ends. Before t_i the trajectory holds its start, after t_f its
/// goal (zero velocity). All times [s], positions [m], angles [rad].

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace clearbag::control {

/// Coefficients (a, b, c, d) of the cubic x(t) = a + b t + c t^2 + d t^3 with x(t_i) = x_i,
/// x(t_f) = x_f, xdot(t_i) = xdot(t_f) = 0, solved from the paper's 4x4 system A p = q (its eq. for
/// the line trajectory). Needs t_f > t_i. Kept as the reference for the closed form used at run
/// time.
Eigen::Vector4d cubic_coefficients_paper(double t_i_s, double t_f_s, double x_i, double x_f);

/// Closed form of the same cubic in normalised time: s(tau) = 3 tau^2 - 2 tau^3, tau = (t - t_i) /
/// T. Returns (s, ds/dtau, d2s/dtau2) with tau clamped to [0, 1] (so outside the interval s is 0 or
/// 1 and the rates are 0).
Eigen::Vector3d cubic_blend(double tau);

/// One sample of a position trajectory.
struct PositionSample {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< velocity [m/s]
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< acceleration [m/s^2]
};

/// Cubic point-to-point position trajectory with zero end velocities.
class CubicPositionTrajectory {
 public:
  CubicPositionTrajectory() = default;
  /// From p_start at t_start_s to p_goal at t_start_s + duration_s. duration_s <= 0 means "jump":
  /// the trajectory is at p_goal from t_start_s on.
  CubicPositionTrajectory(const Eigen::Vector3d& p_start, const Eigen::Vector3d& p_goal,
                          double t_start_s, double duration_s);
  /// Sample at time t_s (any finite t; clamped to the interval).
  PositionSample sample(double t_s) const;
  const Eigen::Vector3d& start() const { return p_start_; }  ///< p_d(t_i) [m]
  const Eigen::Vector3d& goal() const { return p_goal_; }    ///< p_d(t_f) [m]
  double t_start_s() const { return t_start_s_; }            ///< t_i [s]
  double duration_s() const { return duration_s_; }          ///< t_f - t_i [s]

 private:
  Eigen::Vector3d p_start_ = Eigen::Vector3d::Zero(), p_goal_ = Eigen::Vector3d::Zero();
  double t_start_s_ = 0.0, duration_s_ = 0.0;
};

/// One sample of a rotation trajectory.
struct RotationSample {
  Eigen::Matrix3d R_W = Eigen::Matrix3d::Identity();  ///< orientation R_d(t)
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();      ///< angular velocity of R_d in W [rad/s]
  Eigen::Vector3d w_body =
      Eigen::Vector3d::Zero();  ///< the cubic's w(t) (rotation vector, in R_e's frame) [rad]
};

/// R_d(t) = R_e exp(hat(w(t))), w(t) = s(tau) log(R_e^T R_f).
///
/// Angular velocity in W: Rdot_d = R_d hat(J_r(w) wdot), so omega_W = R_d J_r(w) wdot. Because w(t)
/// stays on one axis, J_r(w) wdot = wdot and exp(hat(w)) wdot = wdot, hence omega_W = R_e wdot: the
/// feed-forward the original code left at zero.
class RotationTrajectory {
 public:
  RotationTrajectory() = default;
  /// From R_start (R_e) at t_start_s to R_goal (R_f) at t_start_s + duration_s (<= 0: jump).
  RotationTrajectory(const Eigen::Matrix3d& R_start, const Eigen::Matrix3d& R_goal,
                     double t_start_s, double duration_s);
  /// Sample at time t_s (any finite t; clamped to the interval).
  RotationSample sample(double t_s) const;
  const Eigen::Matrix3d& start() const { return R_start_; }  ///< R_e
  const Eigen::Matrix3d& goal() const { return R_goal_; }    ///< R_f
  /// log(R_e^T R_f) [rad]: the whole rotation, in the start frame.
  const Eigen::Vector3d& total_rotation() const { return w_final_; }

 private:
  Eigen::Matrix3d R_start_ = Eigen::Matrix3d::Identity(), R_goal_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_final_ = Eigen::Vector3d::Zero();
  double t_start_s_ = 0.0, duration_s_ = 0.0;
};

/// A desired end-effector pose with its spatial velocity, both in W.
struct PoseSample {
  Eigen::Vector3d p_WE = Eigen::Vector3d::Zero();      ///< position of E [m]
  Eigen::Matrix3d R_WE = Eigen::Matrix3d::Identity();  ///< orientation of E
  Eigen::Vector3d v_WE = Eigen::Vector3d::Zero();      ///< linear velocity of E in W [m/s]
  Eigen::Vector3d w_WE = Eigen::Vector3d::Zero();      ///< angular velocity of E in W [rad/s]
  /// V_d = (v_WE, w_WE), the feed-forward of the PD law [m/s, rad/s].
  Eigen::Matrix<double, 6, 1> twist() const {
    Eigen::Matrix<double, 6, 1> V;
    V << v_WE, w_WE;
    return V;
  }
};

/// Position cubic and rotation cubic over the same interval.
class PoseTrajectory {
 public:
  PoseTrajectory() = default;
  PoseTrajectory(const Eigen::Isometry3d& X_start, const Eigen::Isometry3d& X_goal,
                 double t_start_s, double duration_s);
  /// Sample at time t_s (any finite t; clamped to the interval).
  PoseSample sample(double t_s) const;
  double t_start_s() const { return position_.t_start_s(); }
  double t_end_s() const { return position_.t_start_s() + position_.duration_s(); }
  const CubicPositionTrajectory& position() const { return position_; }
  const RotationTrajectory& rotation() const { return rotation_; }

 private:
  CubicPositionTrajectory position_;
  RotationTrajectory rotation_;
};

}  // namespace clearbag::control

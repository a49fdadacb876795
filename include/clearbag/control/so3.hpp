#pragma once
/// The rotation group SO(3): hat/vee, exponential and logarithm maps, the right Jacobian.
///
/// Rotation vectors w = phi * u (u a unit axis, phi the angle [rad]). exp and log are robust near
/// phi = 0 (Taylor series) and near phi = pi (log reads the axis from the symmetric part of R).
/// Used by the rotational trajectory of paper II-D-2, R_d(t) = R_e exp(hat(w(t))).

#include <Eigen/Core>

namespace clearbag::control {

/// Skew-symmetric matrix of w: hat(w) v = w x v.
Eigen::Matrix3d hat(const Eigen::Vector3d& w);

/// Inverse of hat: the vector of the skew part of M, (M(2,1), M(0,2), M(1,0)). M need not be
/// exactly skew: the antisymmetric part (M - M^T) / 2 is read.
Eigen::Vector3d vee(const Eigen::Matrix3d& M);

/// Exponential map (Rodrigues): rotation by |w| [rad] about w / |w|. Any finite w; exp(0) = I.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);

/// Logarithm map: the rotation vector w with exp(hat(w)) = R and |w| in [0, pi] [rad] (paper's
/// w = (phi / (2 sin phi) (R - R^T))^vee, made robust near 0 and pi). At exactly pi the sign of the
/// axis is arbitrary (both are valid). R must be a rotation (orthonormal, det +1) up to rounding.
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);

/// Right Jacobian of exp: d/dt exp(hat(w(t))) = exp(hat(w)) hat(J_r(w) wdot), i.e. the body angular
/// velocity of exp(hat(w(t))) is J_r(w) wdot. J_r(w) w = w.
Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& w);

/// Angle [rad] in [0, pi] of the rotation Ra^T Rb (geodesic distance between two rotations).
double rotation_angle_between(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb);

/// Re-orthonormalises a near-rotation (polar projection through the SVD); det +1 guaranteed.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

}  // namespace clearbag::control

#include "clearbag/control/so3.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace clearbag::control {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return W;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& M) {
  return 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double phi2 = w.squaredNorm();
  const double phi = std::sqrt(phi2);
  double a, b;  // sin(phi)/phi, (1 - cos(phi))/phi^2
  if (phi < 1e-4) {
    // Taylor: errors below phi^4/120 and phi^4/720 ~ 1e-18
    a = 1.0 - phi2 / 6.0;
    b = 0.5 - phi2 / 24.0;
  } else {
    a = std::sin(phi) / phi;
    b = (1.0 - std::cos(phi)) / phi2;
  }
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const double cos_phi = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Eigen::Vector3d s = vee(R);  // = sin(phi) u
  const double sin_phi = s.norm();
  const double phi = std::atan2(sin_phi, cos_phi);  // better conditioned than acos near 0 and pi
  if (phi < 1e-4) {
    // phi / sin(phi) = 1 + phi^2 / 6 + ...
    return (1.0 + phi * phi / 6.0) * s;
  }
  if (cos_phi > -0.7) {
    return (phi / sin_phi) * s;
  }
  // Near pi the skew part vanishes: read the axis from the symmetric part instead.
  // R = cos(phi) I + sin(phi) hat(u) + (1 - cos(phi)) u u^T, so
  // (R + R^T)/2 - cos(phi) I = (1 - cos(phi)) u u^T.
  const Eigen::Matrix3d S = 0.5 * (R + R.transpose()) - cos_phi * Eigen::Matrix3d::Identity();
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Eigen::Vector3d u = S.col(k) / std::sqrt(std::max(S(k, k), 1e-300) * (1.0 - cos_phi));
  u.normalize();
  // Pick the sign that agrees with the (small) skew part, when there is one.
  if (u.dot(s) < 0.0) u = -u;
  return phi * u;
}

Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& w) {
  const double phi2 = w.squaredNorm();
  const double phi = std::sqrt(phi2);
  double b, c;  // (1 - cos)/phi^2, (phi - sin)/phi^3
  if (phi < 1e-4) {
    b = 0.5 - phi2 / 24.0;
    c = 1.0 / 6.0 - phi2 / 120.0;
  } else {
    b = (1.0 - std::cos(phi)) / phi2;
    c = (phi - std::sin(phi)) / (phi2 * phi);
  }
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() - b * W + c * W * W;
}

double rotation_angle_between(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  return so3_log(Ra.transpose() * Rb).norm();
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace clearbag::control

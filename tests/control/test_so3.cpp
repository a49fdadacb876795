#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "clearbag/control/so3.hpp"
#include "clearbag/core/angles.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
Eigen::Vector3d random_axis(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}
Eigen::Matrix3d angle_axis(double phi, const Eigen::Vector3d& u) {
  return Eigen::AngleAxisd(phi, u.normalized()).toRotationMatrix();
}
}  // namespace

TEST(So3Hat, HatTimesVectorIsCrossProduct) {
  const Eigen::Vector3d w(0.3, -1.2, 2.0), v(-0.7, 0.1, 0.4);
  EXPECT_NEAR((hat(w) * v - w.cross(v)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((vee(hat(w)) - w).norm(), 0.0, 1e-15);
  EXPECT_NEAR((hat(w) + hat(w).transpose()).norm(), 0.0, 0.0);
}

TEST(So3Exp, MatchesEigenAngleAxisOverAllAngles) {
  std::mt19937 rng(7);
  for (double phi : {0.0, 1e-12, 1e-8, 1e-5, 1e-4, 2e-4, 0.1, 1.0, 2.0, 3.0, kPi - 1e-6, kPi}) {
    const Eigen::Vector3d u = random_axis(rng);
    EXPECT_NEAR((so3_exp(phi * u) - angle_axis(phi, u)).norm(), 0.0, 1e-14) << "phi " << phi;
  }
}

TEST(So3Exp, KnownRotations) {
  // a quarter turn about z takes x to y
  const Eigen::Matrix3d Rz = so3_exp(Eigen::Vector3d(0, 0, kPi / 2));
  EXPECT_NEAR((Rz * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  // a half turn about x is diag(1, -1, -1)
  const Eigen::Matrix3d Rx = so3_exp(Eigen::Vector3d(kPi, 0, 0));
  EXPECT_NEAR((Rx - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm(), 0.0, 1e-15);
}

TEST(So3Log, InvertsExpNearZeroAndNearPi) {
  std::mt19937 rng(11);
  for (double phi : {0.0, 1e-13, 1e-9, 1e-6, 9e-5, 1.1e-4, 0.3, 1.5, 2.3, 2.4, 3.0, kPi - 1e-4,
                     kPi - 1e-7, kPi - 1e-10}) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d w = phi * random_axis(rng);
      const Eigen::Vector3d w2 = so3_log(so3_exp(w));
      // the vector itself comes back (below pi the log is unique) ...
      EXPECT_NEAR((w2 - w).norm(), 0.0, phi > 3.0 ? 1e-6 : 1e-12) << "phi " << phi;
      // ... and in every case exp(log(R)) == R to rounding
      EXPECT_NEAR((so3_exp(w2) - so3_exp(w)).norm(), 0.0, 1e-13) << "phi " << phi;
    }
  }
}

TEST(So3Log, AgreesWithEigenAngleAxisAsSecondMethod) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-3);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix3d R = angle_axis(angle(rng), random_axis(rng));
    const Eigen::AngleAxisd aa(R);
    EXPECT_NEAR((so3_log(R) - aa.angle() * aa.axis()).norm(), 0.0, 1e-10);
  }
}

TEST(So3Log, ExactHalfTurnsGiveAngleOfPi) {
  for (const Eigen::Vector3d& u :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
        Eigen::Vector3d(1, 1, 0).normalized(), Eigen::Vector3d(1, -2, 3).normalized()}) {
    const Eigen::Matrix3d R = angle_axis(kPi, u);
    const Eigen::Vector3d w = so3_log(R);
    EXPECT_NEAR(w.norm(), kPi, 1e-12);
    EXPECT_NEAR(std::abs(w.normalized().dot(u)), 1.0, 1e-12);
    EXPECT_NEAR((so3_exp(w) - R).norm(), 0.0, 1e-12);
  }
  // the paper's R_c = diag(-1, 1, -1) is a half turn about y
  const Eigen::Vector3d w = so3_log(Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix());
  EXPECT_NEAR((w.cwiseAbs() - Eigen::Vector3d(0, kPi, 0)).norm(), 0.0, 1e-12);
}

TEST(So3RightJacobian, MatchesFiniteDifferenceOfExp) {
  // exp(w + dw) ~= exp(w) exp(J_r(w) dw)
  std::mt19937 rng(5);
  for (double phi : {0.0, 1e-6, 0.5, 2.0, 3.0}) {
    const Eigen::Vector3d w = phi * random_axis(rng);
    const Eigen::Matrix3d Jr = so3_right_jacobian(w);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d dw = h * Eigen::Vector3d::Unit(i);
      const Eigen::Vector3d fd = (so3_log(so3_exp(w).transpose() * so3_exp(w + dw)) -
                                  so3_log(so3_exp(w).transpose() * so3_exp(w - dw))) /
                                 (2 * h);
      EXPECT_NEAR((fd - Jr.col(i)).norm(), 0.0, 1e-7) << "phi " << phi << " col " << i;
    }
  }
}

TEST(So3NearestRotation, ProjectsANoisyMatrixOntoSO3) {
  Eigen::Matrix3d M = angle_axis(0.7, Eigen::Vector3d(1, 2, 3));
  M(0, 1) += 1e-3;
  const Eigen::Matrix3d R = nearest_rotation(M);
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_LT((R - M).norm(), 2e-3);
}

#include "clearbag/core/robot_description.hpp"

namespace clearbag {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d LinkDescription::transform(double q_rad) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = origin_xyz;
  X.linear() = rotation_from_rpy(origin_rpy);
  if (revolute) X.rotate(Eigen::AngleAxisd(q_rad, Eigen::Vector3d::UnitZ()));
  return X;
}

std::vector<const LinkDescription*> RobotDescription::joints() const {
  std::vector<const LinkDescription*> out;
  for (const auto& l : chain)
    if (l.revolute) out.push_back(&l);
  return out;
}

JointVector RobotDescription::lower_limits() const {
  JointVector v;
  const auto j = joints();
  for (int i = 0; i < kArmDof; ++i) v[i] = j[i]->lower_rad;
  return v;
}
JointVector RobotDescription::upper_limits() const {
  JointVector v;
  const auto j = joints();
  for (int i = 0; i < kArmDof; ++i) v[i] = j[i]->upper_rad;
  return v;
}
JointVector RobotDescription::velocity_limits() const {
  JointVector v;
  const auto j = joints();
  for (int i = 0; i < kArmDof; ++i) v[i] = j[i]->velocity_limit_rad_s;
  return v;
}

RobotDescription sawyer_description(double tool_length_m) {
  using S = CollisionPrimitive::Shape;
  constexpr double h = 1.57079632679;
  auto sph = [](double r, Eigen::Vector3d xyz) {
    return CollisionPrimitive{S::kSphere, {r, 0, 0}, xyz};
  };
  auto cyl = [](double r, double len, Eigen::Vector3d xyz) {
    return CollisionPrimitive{S::kCylinder, {r, len, 0}, xyz};
  };
  RobotDescription d;
  d.name = "sawyer";
  // link, joint, revolute, xyz, rpy, lower, upper, vel, effort, mass, com, inertia, collisions
  d.chain.push_back({"right_arm_base_link",
                     "",
                     false,
                     {0, 0, 0},
                     {0, 0, 0},
                     0,
                     0,
                     0,
                     0,
                     2.0687,
                     {-0.0006241, -2.8025E-05, 0.065404},
                     {0.0067599, -4.2024E-05, -6.1904E-07, 0.0067877, 1.5888E-05, 0.0074031},
                     {cyl(0.08, 0.24, {0, 0, 0.12})}});
  d.chain.push_back({"right_l0",
                     "right_j0",
                     true,
                     {0, 0, 0.08},
                     {0, 0, 0},
                     -3.0503,
                     3.0503,
                     1.74,
                     80.0,
                     5.3213,
                     {0.024366, 0.010969, 0.14363},
                     {0.053314, 0.0047093, 0.011734, 0.057902, 0.0080179, 0.023659},
                     {sph(0.07, {0.08, 0, 0.23})}});
  d.chain.push_back({"right_l1",
                     "right_j1",
                     true,
                     {0.081, 0.05, 0.237},
                     {-h, h, 0},
                     -3.8095,
                     2.2736,
                     1.328,
                     80.0,
                     4.505,
                     {-0.0030849, -0.026811, 0.092521},
                     {0.022398, -0.00023986, -0.00029362, 0.014613, -0.0060875, 0.017295},
                     {sph(0.07, {0, 0, 0.1225}), cyl(0.07, 0.14, {0, 0, 0.035})}});
  d.chain.push_back({"right_l2",
                     "right_j2",
                     true,
                     {0, -0.14, 0.1425},
                     {h, 0, 0},
                     -3.0426,
                     3.0426,
                     1.957,
                     40.0,
                     1.745,
                     {-0.00016044, -0.014967, 0.13582},
                     {0.025506, 4.4101E-06, 1.4955E-05, 0.0253, -0.0033204, 0.0034179},
                     {cyl(0.06, 0.34, {0, 0, 0.08}), sph(0.06, {0, 0, 0.26})}});
  d.chain.push_back({"right_l3",
                     "right_j3",
                     true,
                     {0, -0.042, 0.26},
                     {-h, 0, 0},
                     -3.0439,
                     3.0439,
                     1.957,
                     40.0,
                     2.5097,
                     {-0.0048135, -0.0281, -0.084154},
                     {0.01016, -9.7452E-06, 0.00026624, 0.0065685, 0.0030316, 0.0069078},
                     {sph(0.06, {0, -0.01, -0.12})}});
  d.chain.push_back({"right_l4",
                     "right_j4",
                     true,
                     {0, -0.125, -0.1265},
                     {h, 0, 0},
                     -2.9761,
                     2.9761,
                     3.485,
                     9.0,
                     1.1136,
                     {-0.0018844, 0.0069001, 0.1341},
                     {0.013557, 1.8109E-05, 0.00013523, 0.013555, 0.0010561, 0.0013658},
                     {cyl(0.045, 0.30, {0, 0, 0.11}), sph(0.06, {0, 0.01, 0.26})}});
  d.chain.push_back({"right_l5",
                     "right_j5",
                     true,
                     {0, 0.031, 0.275},
                     {-h, 0, 0},
                     -2.9761,
                     2.9761,
                     3.485,
                     9.0,
                     1.5625,
                     {0.0061133, -0.023697, 0.076416},
                     {0.0047328, 0.00011526, 4.6269E-05, 0.0029676, -0.0011557, 0.0031762},
                     {sph(0.06, {0, 0, 0.1})}});
  d.chain.push_back({"right_l6",
                     "right_j6",
                     true,
                     {0, -0.11, 0.1053},
                     {-h, -0.17453, 3.1416},
                     -4.7124,
                     4.7124,
                     4.545,
                     9.0,
                     0.3292,
                     {-8.0726E-06, 0.0085838, -0.0049566},
                     {0.00031105, 1.4771E-06, -3.7074E-07, 0.00021549, -8.4533E-06, 0.00035976},
                     {cyl(0.055, 0.05, {0, 0.015, -0.01})}});
  d.chain.push_back({"right_hand",
                     "",
                     false,
                     {0, 0, 0.0245},
                     {0, 0, 1.570796},
                     0,
                     0,
                     0,
                     0,
                     0.0,
                     {0, 0, 0},
                     {},
                     {cyl(0.035, 0.03, {0, 0, 0.02})}});
  d.X_HE = Eigen::Isometry3d::Identity();
  d.X_HE.translation() = Eigen::Vector3d(0, 0, tool_length_m);
  // Intera's "neutral" pose: arm raised over the table in front of the robot.
  d.q_neutral << 0.0, -1.18, 0.0, 2.18, 0.0, 0.57, 3.3161;
  return d;
}

}  // namespace clearbag

#include "clearbag/control/kinematics.hpp"

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::control {

ArmModel::ArmModel(const RobotDescription& d) {
  int j = 0;
  for (const auto& l : d.chain) {
    Link link;
    link.name = l.link_name;
    link.X_parent_child_zero = l.transform(0.0);
    if (l.revolute) {
      if (j >= kArmDof)
        throw ConfigError("robot description '" + d.name + "': more than 7 revolute joints");
      link.joint_index = j;
      joint_link_index[j] = static_cast<int>(links.size());
      ++j;
    }
    links.push_back(link);
  }
  if (j != kArmDof)
    throw ConfigError("robot description '" + d.name + "': expected 7 revolute joints, got " +
                      std::to_string(j));
  X_HE = d.X_HE;
  lower_rad = d.lower_limits();
  upper_rad = d.upper_limits();
  velocity_limit_rad_s = d.velocity_limits();
  q_neutral = d.q_neutral;
  // Reach bound: distance from the origin of the first joint's child (right_l0, on the j0 axis and
  // fixed in W) to E is at most the sum of the offsets that follow it.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const int first = joint_link_index[0];
  for (int i = 0; i <= first; ++i) X = X * links[i].X_parent_child_zero;
  p_W_shoulder = X.translation();
  max_reach_m = X_HE.translation().norm();
  for (size_t i = first + 1; i < links.size(); ++i)
    max_reach_m += links[i].X_parent_child_zero.translation().norm();
}

void forward_kinematics(const ArmModel& model, const JointVector& q, KinematicsWorkspace& ws) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const size_t n = model.links.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& l = model.links[i];
    X = X * l.X_parent_child_zero;
    if (l.joint_index >= 0) {
      const double c = std::cos(q[l.joint_index]), s = std::sin(q[l.joint_index]);
      // X * Rz(q): rotate the first two columns of the rotation.
      const Eigen::Vector3d x = X.linear().col(0), y = X.linear().col(1);
      X.linear().col(0) = c * x + s * y;
      X.linear().col(1) = -s * x + c * y;
    }
    ws.X_W_link[i] = X;
  }
  ws.X_WH = X;
  ws.X_WE = X * model.X_HE;
}

void jacobian_WE(const ArmModel& model, const KinematicsWorkspace& ws, Jacobian67& J) {
  const Eigen::Vector3d p_WE = ws.X_WE.translation();
  for (int i = 0; i < kArmDof; ++i) {
    const Eigen::Isometry3d& X = ws.X_W_link[model.joint_link_index[i]];
    const Eigen::Vector3d z = X.linear().col(2);
    J.block<3, 1>(0, i) = z.cross(p_WE - X.translation());
    J.block<3, 1>(3, i) = z;
  }
}

Eigen::Isometry3d tool_pose(const ArmModel& model, const JointVector& q) {
  KinematicsWorkspace ws(model);
  forward_kinematics(model, q, ws);
  return ws.X_WE;
}

}  // namespace clearbag::control

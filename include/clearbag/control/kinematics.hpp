#pragma once
/// Forward kinematics and the geometric Jacobian of the arm, built from the one RobotDescription.
///
/// A const ArmModel (fixed link transforms, limits, tool offset) plus a KinematicsWorkspace (link
/// poses of the last evaluation): no allocation per call. Frames (docs/frames.md): W the arm base
/// (right_arm_base_link), H the right_hand flange, E the tool point between the fingertip pads,
/// X_WE = X_WH * X_HE.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot.hpp"
#include "clearbag/core/robot_description.hpp"

namespace clearbag::control {

/// 6x7 geometric Jacobian in W: rows 0-2 the linear velocity of point E, rows 3-5 the angular
/// velocity of frame E, both expressed in W: (v_WE; w_WE) = J_WE qdot.
using Jacobian67 = Eigen::Matrix<double, 6, kArmDof>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The arm as the kinematics needs it (immutable after construction).
struct ArmModel {
  struct Link {
    std::string name;  ///< child link name, e.g. "right_l3"
    Eigen::Isometry3d X_parent_child_zero = Eigen::Isometry3d::Identity();  ///< at q = 0
    int joint_index = -1;  ///< 0..6 for revolute links, -1 fixed
  };
  std::vector<Link> links;  ///< base -> right_hand, in chain order (the last is H)
  std::array<int, kArmDof> joint_link_index{};  ///< index into links of the link joint i moves
  Eigen::Isometry3d X_HE = Eigen::Isometry3d::Identity();  ///< tool point in the flange
  JointVector lower_rad, upper_rad;                        ///< position limits [rad]
  JointVector velocity_limit_rad_s;                        ///< Sawyer velocity limits [rad/s]
  JointVector q_neutral;                                   ///< start pose [rad]
  double max_reach_m = 0.0;  ///< upper bound on |p_WE - p_W,l0| (sum of link offsets after
                             ///< right_l0, plus the tool) [m]
  Eigen::Vector3d p_W_shoulder =
      Eigen::Vector3d::Zero();  ///< origin of right_l0 (on the j0 axis) [m]

  /// Builds the model. Throws ConfigError if the description does not have exactly 7 revolute
  /// joints.
  explicit ArmModel(const RobotDescription& description);
};

/// Link poses of one evaluation.
struct KinematicsWorkspace {
  explicit KinematicsWorkspace(const ArmModel& model) : X_W_link(model.links.size()) {}
  std::vector<Eigen::Isometry3d> X_W_link;  ///< pose of every link frame in W (model.links order)
  Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();  ///< right_hand flange
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();  ///< tool point
};

/// Fills ws with every link pose, X_WH and X_WE at joint angles q [rad]. No allocation.
void forward_kinematics(const ArmModel& model, const JointVector& q_rad, KinematicsWorkspace& ws);

/// Geometric Jacobian J_WE from the link poses in ws (call forward_kinematics first). Column i:
/// (z_i x (p_WE - p_i); z_i) with z_i the axis of joint i and p_i a point on it, both in W.
void jacobian_WE(const ArmModel& model, const KinematicsWorkspace& ws, Jacobian67& J_WE);

/// Convenience (allocates a workspace): X_WE(q).
Eigen::Isometry3d tool_pose(const ArmModel& model, const JointVector& q_rad);

}  // namespace clearbag::control

#pragma once
/// The one robot description that the controller's kinematics and the simulator both read.
///
/// Numbers from ../shared/reference/sawyer.md (Rethink Sawyer right arm, as published in its URDF).
/// Lengths in metres, angles in radians, masses in kilograms. Each joint's origin is the pose of
/// the child link frame in the parent link frame (xyz, then fixed-axis roll-pitch-yaw as in URDF);
/// every revolute joint turns about its child frame's z axis.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "clearbag/core/robot.hpp"

namespace clearbag {

/// A collision primitive in a link frame.
struct CollisionPrimitive {
  enum class Shape { kSphere, kCylinder, kBox };
  Shape shape = Shape::kSphere;
  Eigen::Vector3d size =
      Eigen::Vector3d::Zero();  ///< sphere: (r,-,-); cylinder: (r, length,-); box: full sizes
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  ///< origin in the link frame [m]
};

/// One link and the joint that carries it.
struct LinkDescription {
  std::string link_name;   ///< child link, e.g. "right_l0"
  std::string joint_name;  ///< e.g. "right_j0"; empty for fixed links
  bool revolute = true;
  Eigen::Vector3d origin_xyz = Eigen::Vector3d::Zero();  ///< child frame in parent [m]
  Eigen::Vector3d origin_rpy = Eigen::Vector3d::Zero();  ///< child frame in parent [rad]
  double lower_rad = 0, upper_rad = 0;                   ///< position limits [rad]
  double velocity_limit_rad_s = 0;                       ///< [rad/s]
  double effort_limit_nm = 0;                            ///< [N m]
  double mass_kg = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< centre of mass in the link frame [m]
  std::array<double, 6> inertia{};  ///< ixx ixy ixz iyy iyz izz [kg m^2] about the com
  std::vector<CollisionPrimitive> collisions;

  /// Pose of the child frame in the parent frame at joint angle q [rad] (q ignored for fixed
  /// links).
  Eigen::Isometry3d transform(double q_rad) const;
};

/// The arm from base to the right_hand flange, plus the tool (fingertip centre) offset.
struct RobotDescription {
  std::string name;
  std::vector<LinkDescription> chain;  ///< base -> right_hand in order: mount, j0..j6, hand
  /// Pose of the tool point E (between the fingertip pads) in the right_hand flange frame H.
  /// E's axes are H's: z out of the flange, y the fingers' sliding (closing) direction.
  Eigen::Isometry3d X_HE = Eigen::Isometry3d::Identity();
  JointVector q_neutral = JointVector::Zero();  ///< a comfortable start pose [rad]

  /// The seven revolute links, in joint order (pointers into chain).
  std::vector<const LinkDescription*> joints() const;
  JointVector lower_limits() const;
  JointVector upper_limits() const;
  JointVector velocity_limits() const;
};

/// URDF roll-pitch-yaw (fixed axes x, then y, then z) to a rotation: R = Rz(yaw) Ry(pitch)
/// Rx(roll).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

/// Distance from the right_hand flange to the centre of the fingertip pads of the gripper [m].
inline constexpr double kDefaultToolLengthM = 0.15;

/// The Sawyer right arm with the Rethink electric parallel gripper. `tool_length_m` is the distance
/// along the flange's z axis from right_hand to the point between the fingertip pads [m].
RobotDescription sawyer_description(double tool_length_m = kDefaultToolLengthM);

}  // namespace clearbag

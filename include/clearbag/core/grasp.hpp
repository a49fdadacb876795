#pragma once
/// Grasp proposals and grasp poses. Metres and radians; frames as in docs/frames.md.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace clearbag {

/// A top-down parallel-jaw grasp in the robot base frame W.
struct GraspPose {
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();  ///< grasp point G (between the fingertips) [m]
  double theta_rad = 0.0;  ///< yaw of the grasp line (the crease or edge to pinch) about +z_W,
                           ///< from +x_W toward +y_W, in [0, pi) [rad]
};

/// Rotation of the grasp frame G in W for a top-down grasp at yaw theta: x_G along the grasp line,
/// z_G pointing down (into the table), y_G the fingers' closing direction. R_WG = Rz(theta)
/// diag(1,-1,-1).
inline Eigen::Matrix3d R_WG_from_yaw(double theta_rad) {
  return (Eigen::AngleAxisd(theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
          Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
}

/// One proposal from a grasp planner: where in the image, at what angle, how good.
struct GraspProposal {
  Eigen::Vector2d uv_px =
      Eigen::Vector2d::Zero();  ///< pixel (u right, v down) in the full frame [px]
  double theta_image_rad =
      0.0;  ///< undirected line angle in the image, counter-clockwise on screen
            ///< from the image u axis, in [0, pi): direction (cos, -sin) in (u, v)
  std::optional<double> score;  ///< planner's confidence, higher is better (unitless)
  std::optional<GraspPose>
      pose;              ///< the proposal mapped into W, once a camera model has been applied
  double stamp_s = 0.0;  ///< stamp of the frame it came from [s]
};

}  // namespace clearbag

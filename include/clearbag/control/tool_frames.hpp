#pragma once
/// From a grasp (p_WG, theta) to the tool pose X_WE the controller tracks (docs/frames.md).
///
/// At the grasp the tool point E sits on G and E's axes are G's: x_E along the grasp line, y_E the
/// fingers' closing direction, z_E down. So R_WE = R_WG_from_yaw(theta) = Rz(theta) diag(1, -1,
/// -1). A parallel gripper is the same grasp under a half turn about the vertical, so theta and
/// theta + pi are both valid; the helpers here pick the one closer to the current orientation,
/// which keeps the wrist's turn within a quarter turn and away from the ends of right_j6.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "clearbag/core/grasp.hpp"

namespace clearbag::control {

/// R_WG_from_yaw(theta) or R_WG_from_yaw(theta + pi), whichever is the smaller rotation from
/// R_WE_now.
Eigen::Matrix3d top_down_rotation_closest_to(double theta_rad, const Eigen::Matrix3d& R_WE_now);

/// Like top_down_rotation_closest_to, but mindful of the last joint (right_j6, whose axis is z_E):
/// turning from R_WE_now to a candidate turns j6 by about the z component of log(R_WE_now^T R).
/// Among the two candidates whose predicted j6 angle stays min_margin_rad inside [lower, upper],
/// the smaller rotation wins; if neither does, the one with more room. q_wrist_rad is j6 now [rad].
Eigen::Matrix3d top_down_rotation_within_wrist_range(double theta_rad,
                                                     const Eigen::Matrix3d& R_WE_now,
                                                     double q_wrist_rad, double lower_rad,
                                                     double upper_rad, double min_margin_rad = 0.3);

/// The grasp's rotation when the grasp is then carried to a pose of yaw theta_carry_rad (the
/// executor's lift): of the two candidates whose predicted right_j6 stays min_margin_rad inside
/// its range (as top_down_rotation_within_wrist_range), the one from which the turn while carrying
/// (to top_down_rotation_within_wrist_range(theta_carry_rad, ...) from there) is smaller; a tie
/// (within 1e-9 rad) goes to the smaller turn from R_WE_now. The turn happens before the object is
/// held instead of with a bag swinging from the pads. If neither candidate is in range, as
/// top_down_rotation_within_wrist_range.
Eigen::Matrix3d top_down_rotation_for_carry(double theta_rad, double theta_carry_rad,
                                            const Eigen::Matrix3d& R_WE_now, double q_wrist_rad,
                                            double lower_rad, double upper_rad,
                                            double min_margin_rad = 0.3);

/// Tool pose for a grasp: p_WE = p_WG, R_WE from top_down_rotation_closest_to.
Eigen::Isometry3d tool_pose_for_grasp(const GraspPose& grasp, const Eigen::Matrix3d& R_WE_now);

/// The paper's end-effector rotation R_f = R_c Rz(theta_d), R_c = diag(-1, 1, -1). In our terms
/// R_c Rz(theta_d) = R_WG_from_yaw(pi - theta_d): the paper's theta_d turns about the downward tool
/// axis, so it is our yaw with the opposite sense (modulo the gripper's half turn).
Eigen::Matrix3d paper_R_f(double theta_d_rad);

}  // namespace clearbag::control

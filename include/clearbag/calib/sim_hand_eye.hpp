#pragma once
/// The hand-eye calibration in simulation: a small MuJoCo scene (its own MJCF, not the trial
/// world) with the RGB camera and a plate carrying a ChArUco board texture, drawn at run time with
/// cv::aruco and loaded as a MuJoCo texture. The plate is fixed to the arm's frame E at a pose
/// X_EB the calibration does not know, and the camera sits at the trial world's nominal pose
/// (sim::CameraParams) moved by a seeded random offset the calibration does not know either. Each
/// view places the plate (a mocap body) at X_WE_i X_EB for an arm pose X_WE_i chosen so that the
/// board faces the camera from 0.30-0.45 m, tilted up to 35 deg; MuJoCo renders it (EGL, 4x
/// multisampling) and the image gets sensor noise. The arm's links are not drawn.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clearbag/calib/charuco.hpp"
#include "clearbag/calib/hand_eye.hpp"

namespace clearbag::calib {

struct SimHandEyeConfig {
  int poses = 15;                        ///< views [-], >= 3
  std::uint64_t seed = 0;                ///< camera offset, arm poses and noise
  int width_px = 1280, height_px = 720;  ///< image size [px] (the focal length scales with it)
  double camera_offset_m = 0.02;         ///< sd of the camera's position offset per axis [m]
  double camera_offset_rad = 0.035;      ///< sd of its rotation offset per axis [rad]
  double image_noise = 0.01;             ///< sd of the additive pixel noise [share of full scale]
  /// sd of a random error of each reported arm pose (position per axis [m], rotation per axis
  /// [rad]): the robot's own kinematic error; 0 = exact poses.
  double arm_pose_noise_m = 0.0, arm_pose_noise_rad = 0.0;
  CharucoBoardSpec board;
  void validate() const;  ///< throws ConfigError naming the field
};

struct SimHandEyeViews {
  PinholeIntrinsics K;  ///< the rendering camera's intrinsics
  Eigen::Isometry3d X_WC_true, X_WC_nominal, X_EB_true;
  std::vector<Eigen::Isometry3d> X_WE;  ///< the arm poses as reported (with arm_pose_noise)
  std::vector<cv::Mat> images;          ///< BGR renders, one per pose
};

/// Renders the views. Throws std::runtime_error when no EGL context can be made.
SimHandEyeViews render_hand_eye_views(const SimHandEyeConfig& config);

/// The MJCF of the scene for one camera pose (texture_png: the board image file).
std::string hand_eye_scene_mjcf(const SimHandEyeConfig& config, const PinholeIntrinsics& K,
                                const Eigen::Isometry3d& X_WC, const std::string& texture_png);

}  // namespace clearbag::calib

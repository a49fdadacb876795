#pragma once
/// Eye-to-hand calibration: where a fixed camera C sits in the robot base W, from a calibration
/// board B held by the arm at N poses (docs/calibration.md).
///
/// At pose i the arm reports X_WE_i (the frame E the board is fixed to: the flange or the tool
/// point, from the kinematics) and the camera sees board corners p_B,k at pixels uv_ik. The
/// unknowns are X_WC and the board's pose in E, X_EB, linked by X_CB_i = X_WC^-1 X_WE_i X_EB.
///
///  1. Each view's board pose X_CB_i by PnP (cv::solvePnP, the lens distortion included).
///  2. A closed-form start from cv::calibrateRobotWorldHandEye (Shah's method) on X_CB_i and
///  X_WE_i.
///  3. Optionally (refine_reprojection), Levenberg-Marquardt on the reprojection error of every
///     corner of every view over both unknowns (12 parameters). It treats the arm poses as exact:
///     in the simulation it is better with exact poses and worse with a real arm's pose errors
///     (docs/calibration.md, "Accuracy in simulation"), so it is off by default.
///
/// Residuals per view: the reprojection RMS [px] of the solution, and its pose consistency: that
/// view's own estimate X_WC_i = X_WE_i X_EB X_CB_i^-1 against X_WC [m, rad].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "clearbag/core/camera_model.hpp"

namespace clearbag::calib {

/// The board corners one image shows: p_B [m] in the board frame, uv [px] in the image.
struct BoardObservation {
  std::vector<Eigen::Vector3d> p_B;
  std::vector<Eigen::Vector2d> uv_px;
};

/// One arm pose and what the camera saw there.
struct HandEyeSample {
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  BoardObservation board;
  std::string name;  ///< e.g. the image file, for the report
};

struct HandEyeOptions {
  int min_corners = 6;               ///< views with fewer corners are left out [-]
  bool refine_reprojection = false;  ///< step 3 (off: the closed form is the result)
  int max_iterations = 100;          ///< Levenberg-Marquardt iterations of step 3 [-]
  /// While the worst view's reprojection RMS after the fit exceeds this, it is left out and the
  /// fit repeated (at most a third of the views) [px].
  double outlier_rms_px = 2.0;
  void validate() const;  ///< throws ConfigError naming the field
};

enum class HandEyeStatus { kOk, kTooFewViews, kDegenerate };
const char* to_string(HandEyeStatus status);

/// Per-view residuals.
struct HandEyeViewResidual {
  std::string name;
  int corners = 0;
  bool used = false;                 ///< in the final fit
  double reprojection_rms_px = 0.0;  ///< of the final X_WC, X_EB [px]
  double position_error_m = 0.0;     ///< |p_WC_i - p_WC| [m]
  double rotation_error_rad = 0.0;   ///< angle of R_WC^T R_WC_i [rad]
};

struct HandEyeResult {
  HandEyeStatus status = HandEyeStatus::kTooFewViews;
  std::string message;  ///< why, when not kOk
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_EB = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WC_closed_form =
      Eigen::Isometry3d::Identity();  ///< step 2 (= X_WC unless refined)
  double reprojection_rms_px = 0.0;   ///< over all corners of the used views [px]
  int views_used = 0;
  int iterations = 0;
  std::vector<HandEyeViewResidual> views;  ///< one per sample, in input order
  bool ok() const { return status == HandEyeStatus::kOk; }
};

/// Needs at least 3 views with min_corners corners and rotations about two different axes
/// between them (kDegenerate otherwise). Throws InputError for non-finite input.
HandEyeResult solve_eye_to_hand(const PinholeIntrinsics& K,
                                const std::vector<HandEyeSample>& samples,
                                const HandEyeOptions& options = {});

/// A board pose in the camera from one view (PnP with the distortion of K); false when it fails.
bool board_pose_in_camera(const PinholeIntrinsics& K, const BoardObservation& obs,
                          Eigen::Isometry3d& X_CB);

/// Angle of R_a^T R_b [rad] and |p_a - p_b| [m]: how far apart two poses are.
double rotation_distance_rad(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b);
double position_distance_m(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b);

}  // namespace clearbag::calib

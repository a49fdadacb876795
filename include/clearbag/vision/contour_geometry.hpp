#pragma once
/// Geometry of contours and the ball: the pure functions the classical planners share.
///
/// Pixels: (u, v), u right, v down [px]. Image angles: undirected, counter-clockwise on screen from
/// the u axis, in [0, pi) [rad]: the direction (cos theta, -sin theta) in (u, v).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace clearbag::vision {

/// The ball as a circle in the image.
struct Ball {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< centre (u, v) [px]
  double radius_px = 0.0;                               ///< radius [px]
};

/// What the planner needs of one contour.
struct ContourStats {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  ///< centroid from the area moments [px]
  double area_px2 = 0.0;                                  ///< |m00| [px^2]
  double perimeter_px = 0.0;                              ///< closed arc length [px]
  double theta_image_rad =
      0.0;                  ///< principal axis of the points (total least squares) [rad, [0, pi)]
  double axis_ratio = 0.0;  ///< sqrt(minor / major eigenvalue) of the point scatter, 0 = a line
};

/// Principal axis (total least squares line) of a point set: the eigenvector of the point scatter
/// with the largest eigenvalue, as an undirected image angle [rad, in [0, pi)]. Unlike the
/// original's y-on-x regression it has no trouble with vertical lines: points along v give pi/2.
/// Returns nullopt for fewer than 2 distinct points.
std::optional<double> principal_axis_angle(const std::vector<cv::Point>& points,
                                           double* axis_ratio = nullptr);

/// Centroid, area, perimeter and angle of a contour. Returns nullopt for degenerate contours: fewer
/// than 3 points, zero area moments (m00 below min_area_px2: a 1-px-wide edge traced out and back,
/// where the original code divided by zero), or a non-finite result.
std::optional<ContourStats> contour_stats(const std::vector<cv::Point>& contour,
                                          double min_area_px2 = 1e-9);

/// One contour that qualified (perimeter over the threshold, centroid outside the ball's
/// clearance).
struct RankedContour {
  int contour_index = -1;  ///< index into the planner's contour list
  ContourStats stats;
  double clearance_px = 0.0;       ///< |centroid - ball centre| - factor x radius [px], > 0
  std::optional<double> height_m;  ///< raised above the table (depth-aware planner only) [m]
  double cost = 0.0;  ///< what the ranking sorts by, lower first (clearance / radius here)
};

/// The paper's choice, as a ranking: among `stats` (nullopt entries are skipped as degenerate) with
/// perimeter > min_perimeter_px, those whose clearance |c - ball| - factor * r is positive, sorted
/// by clearance (smallest first, ties by index). The paper takes the first.
std::vector<RankedContour> rank_by_ball_clearance(
    const std::vector<std::optional<ContourStats>>& stats, const Ball& ball,
    double min_perimeter_px, double clearance_factor);

/// The largest (by area) external contour of a binary mask and its minimum enclosing circle, or
/// nullopt when the mask has no contour. `contours` is a reusable buffer.
std::optional<Ball> largest_blob_circle(const cv::Mat& mask_u8,
                                        std::vector<std::vector<cv::Point>>& contours);

}  // namespace clearbag::vision

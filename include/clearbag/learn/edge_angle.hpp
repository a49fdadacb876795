#pragma once
/// Orientation of colour edges in a network-size frame, for the grasp angle of a proposal.
///
/// The real labels lie mostly along the bag's outline against the green mat (or along creases),
/// with the grasp line along the edge: the tangent of the local edge there gives the labelled
/// angle within 20 degrees for most frames. The edges are those of the "greenness"
/// g - (r + b) / 2 (film against mat), oriented by the structure tensor (the Gaussian-weighted
/// outer product of the Sobel gradient), which is well defined for an undirected line.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

namespace clearbag::learn {

/// Structure-tensor components of a frame's greenness, each CV_32FC1 of the frame's size.
struct EdgeField {
  cv::Mat jxx, jyy, jxy;  ///< smoothed gx * gx, gy * gy, gx * gy (Sobel 3x3 units squared)
};

/// The edge field of a CV_8UC3 BGR frame (any size); `sigma_px` is the smoothing of the tensor
/// [px of that frame]. Throws InputError for an empty frame or another type.
EdgeField edge_field(const cv::Mat& color_bgr, double sigma_px = 1.5);

/// The tangent of the edge at pixel `uv_px` (rounded to the nearest pixel, clamped into the
/// frame), as an undirected grasp angle in [0, pi): counter-clockwise on screen from the image x
/// axis (direction (cos θ, -sin θ) in pixel coordinates, y down). nullopt where the frame has no
/// edge there (tensor trace below `min_energy`) or `uv_px` is not finite.
std::optional<double> edge_tangent_rad(const EdgeField& field, const Eigen::Vector2d& uv_px,
                                       double min_energy = 1.0);

/// The pixel within `radius_px` of `uv_px` (rounded, clamped into the frame) where the edge is
/// strongest (largest tensor trace; the nearest of equals), as the point to grasp on the edge
/// rather than beside it. `uv_px` itself where no pixel there reaches `min_energy` or it is not
/// finite.
Eigen::Vector2d snap_to_edge(const EdgeField& field, const Eigen::Vector2d& uv_px, double radius_px,
                             double min_energy = 1.0);

}  // namespace clearbag::learn

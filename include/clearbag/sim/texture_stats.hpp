#pragma once
/// Texture statistics of camera frames, per region, as the paper's data pipeline sees them: how
/// much fine detail (spectral high band, Laplacian), which way the gradients point, and what the
/// classical planner's edge and contour steps make of it. Used by `clearbag lab realism` to put
/// simulated frames beside the real recordings (docs/sim_rendering.md, "Texture statistics").
///
/// All statistics work on grey levels (cv::COLOR_BGR2GRAY, [0, 255]) of one frame at a time; the
/// Set functions pool a list of frames (sums over all their region pixels), so a set's value is
/// not dominated by frames where a region is small.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace clearbag::sim {

/// The paper's pipeline at any size: the centre quarter (middle half of width and height), one
/// cv::resize to `size` with OpenCV's default bilinear interpolation.
cv::Mat to_pipeline_frame(const cv::Mat& full, cv::Size size);

/// Grey levels of an 8-bit BGR (or already grey) frame as CV_32F in [0, 255].
cv::Mat grey_levels(const cv::Mat& frame);

/// The frame's components above half the Nyquist radius: the inverse DFT of the spectrum with every
/// frequency (fx, fy) [cycles/px] of radius sqrt(fx^2 + fy^2) <= 0.25 removed (an ideal radial
/// high-pass; the DFT is periodic, so no window). CV_32F, the size of `grey`.
cv::Mat high_band(const cv::Mat& grey);

/// Gradient orientation bins: undirected angles [0, pi) in 18 bins of 10 degrees.
inline constexpr int kOrientationBins = 18;
using OrientationHist = std::array<double, kOrientationBins>;

/// Sums of one region over one or more frames; the statistics are ratios of these sums.
struct TextureSums {
  double pixels = 0;
  /// The region's own spectrum: the frame with every pixel outside the region set to the region's
  /// mean (in that frame), high_band of that; these are the sums of its high_band^2 and of its
  /// (grey - mean)^2 over the frame (for the whole frame: the frame's own).
  double high_energy = 0;
  double total_energy = 0;
  double abs_laplacian = 0;  ///< sum of |Laplacian| (cv::Laplacian, ksize 1: 4-neighbour kernel)
  OrientationHist orientation{};  ///< Sobel 3x3 gradient magnitude per orientation bin

  /// High-band share of the region's energy [-]: for a whole frame this is exactly the share of
  /// the DFT's non-DC energy above half the Nyquist radius (Parseval). 0 for an empty region.
  double high_band_share() const;
  /// Mean |Laplacian| [grey levels]. 0 for an empty region.
  double mean_abs_laplacian() const;
  /// The orientation histogram normalised to sum 1 (all zero when no gradient).
  OrientationHist orientation_hist() const;
  TextureSums& operator+=(const TextureSums& o);
};

/// Texture sums of `grey` (CV_32F, from grey_levels) over the non-zero pixels of `mask` (CV_8U,
/// same size; empty = the whole frame).
TextureSums texture_sums(const cv::Mat& grey, const cv::Mat& mask = {});

/// Bhattacharyya distance between two orientation histograms (0 same, 1 disjoint), as
/// cv::HISTCMP_BHATTACHARYYA: sqrt(1 - sum sqrt(p q)) of the normalised histograms. 1 when either
/// is empty.
double orientation_distance(const OrientationHist& a, const OrientationHist& b);

/// The median of `values` (the mean of the middle two for an even count); NaN when empty.
double median(std::vector<double> values);

/// The camera noise seen between two frames of one scene: the robust standard deviation of one
/// frame's grey level, 1.4826 x the median absolute deviation of the difference b - a (less its
/// median, so a change of exposure does not count) over sqrt(2), over the non-zero pixels of
/// `mask` [grey levels]. A pixel that changed (something moved there) is an outlier the median
/// ignores while fewer than half do. `grey_a` and `grey_b`: CV_32F grey levels (unrounded luma
/// measures finer than grey_levels' whole levels). NaN when the mask holds fewer than
/// kMinNoisePixels pixels or the two frames are equal on it (a repeated frame has no noise to
/// measure). InputError for frames or a mask of different sizes or types.
inline constexpr int kMinNoisePixels = 100;
double frame_noise_sd(const cv::Mat& grey_a, const cv::Mat& grey_b, const cv::Mat& mask);

/// What the classical planner saw in one frame, reduced to the statistics compared with the real
/// frames. Contours are in image pixels; `px_scale` is image px per reference px (1280x720).
struct PlannerViewInput {
  std::vector<std::vector<cv::Point>> contours;  ///< the planner's external Canny contours
  std::vector<double>
      perimeters_px;  ///< closed arc length per contour [image px]; < 0 = degenerate
  std::vector<Eigen::Vector2d> centroids_px;  ///< per contour, the planner's centroid [image px]
  double px_scale = 1.0;
  bool has_ball = false;
  Eigen::Vector2d ball_centre_px = Eigen::Vector2d::Zero();
  double ball_radius_px = 0;
  cv::Mat outline_band;  ///< CV_8U, non-zero near the bag's outline; empty = unknown
  cv::Mat edges;         ///< the planner's Canny edge map (CV_8U), for the edge density
};

/// Sums of the planner's view over frames.
struct PlannerViewSums {
  int frames = 0;
  double edge_pixels = 0, pixels = 0;
  int long_contours = 0;           ///< contours longer than min_perimeter_ref_px
  double long_length_ref_px = 0;   ///< their summed perimeters [reference px]
  int with_ball = 0;               ///< of them, in frames with a ball
  double ball_distance_radii = 0;  ///< summed centroid distance to the ball centre [ball radii]
  int on_outline = 0;              ///< of them, with at least half their points in the outline band
  int with_outline = 0;            ///< of them, in frames with an outline band
  int frames_with_ball = 0;        ///< frames in which the planner found the ball
  double ball_radius_ref_px = 0;   ///< their summed ball radii [reference px]
  double edge_density() const { return pixels > 0 ? edge_pixels / pixels : 0.0; }
  double long_contours_per_frame() const {
    return frames > 0 ? double(long_contours) / frames : 0.0;
  }
  double mean_length_ref_px() const {
    return long_contours > 0 ? long_length_ref_px / long_contours : 0.0;
  }
  double mean_ball_distance_radii() const {
    return with_ball > 0 ? ball_distance_radii / with_ball : 0.0;
  }
  double outline_share() const {
    return with_outline > 0 ? double(on_outline) / with_outline : 0.0;
  }
  double mean_ball_radius_ref_px() const {
    return frames_with_ball > 0 ? ball_radius_ref_px / frames_with_ball : 0.0;
  }
  PlannerViewSums& operator+=(const PlannerViewSums& o);
};

/// One frame's contribution (contours longer than min_perimeter_ref_px, the planner's 200).
PlannerViewSums planner_view_sums(const PlannerViewInput& in, double min_perimeter_ref_px = 200.0);

}  // namespace clearbag::sim

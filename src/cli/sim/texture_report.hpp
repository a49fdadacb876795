#pragma once
// Texture statistics of frame sets for `clearbag lab realism` and `clearbag lab choices`: per
// colour region (sim/realism.hpp's ColourRegion) and as the classical planner sees the frame, with
// the real sessions' range beside the simulated value (docs/sim_rendering.md).
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clearbag/sim/texture_stats.hpp"
#include "clearbag/vision/classical_planner.hpp"

namespace clearbag::cli {

/// Pixels that are not mat-coloured (OpenCV HSV: mat H 60-100 with S > 80), opened and closed by
/// one pixel: the film (and ball, zip) as the camera sees it. One rule for real and sim frames.
cv::Mat not_mat_mask(const cv::Mat& bgr);
/// The band along a mask's boundary, `half` px either side (the image border is not a boundary).
cv::Mat boundary_band(const cv::Mat& mask, int half);
/// The outline band's half width at a data-frame size: 1 px at 64x36 (10 px of the full frame),
/// scaled with the width.
int outline_band_half_px(int width_px);

/// Texture regions: the whole frame, then the ColourRegions.
inline constexpr int kTextureRegions = 5;
const char* texture_region_name(int r);  ///< "all", "mat", "film", "ball", "zip"

/// Pooled sums of one set of data frames (one size).
struct TextureSet {
  std::array<sim::TextureSums, kTextureRegions> regions;
  sim::PlannerViewSums planner;
  int frames = 0;
  /// Adds one data frame (8-bit BGR, a centre-quarter crop resized): texture per region, and the
  /// classical planner run on it with the paper's data-frame camera for its size.
  void add(const cv::Mat& bgr, vision::ClassicalPlannerBase& planner_ref);
  /// The camera noise between two frames of one scene (sim::frame_noise_sd) on the pixels that are
  /// mat in both, eroded by one pixel so that the film's edge does not count; one value per pair.
  std::vector<double> mat_noise_sd;
  /// Adds one pair of consecutive data frames (8-bit BGR, one size) to mat_noise_sd, where it
  /// measures (enough mat pixels, the frames not equal).
  void add_pair(const cv::Mat& bgr_a, const cv::Mat& bgr_b);
};

/// The report of one size: per statistic the simulated value, the real sessions' min and max
/// (each session alone; for the orientation distance, each session against the other sessions
/// pooled, the sim against all of them) and whether the sim lies within. `real_sessions` may be
/// empty (no real frames of this size): then only the sim values. `sim_parts` adds the simulated
/// value per named part (e.g. flat, crumpled).
nlohmann::json texture_report(const std::vector<TextureSet>& real_sessions, const TextureSet& sim,
                              const std::vector<std::pair<std::string, TextureSet>>& sim_parts);

/// The report as a text table (one line per statistic).
std::string texture_table(const nlohmann::json& report, const std::string& size_name);

}  // namespace clearbag::cli

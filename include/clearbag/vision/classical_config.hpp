#pragma once
/// Every parameter of the classical planners (paper section II-C-1 and its code), in one struct.
///
/// Pixel quantities are given in pixels of the paper's reference frame: 1280x720 at 22 px/cm on the
/// table. A planner converts them to the image it is given with a scale factor s (see
/// image_px_scale()): lengths are multiplied by s, odd kernel sizes become the nearest odd size to
/// k * s (at least 1), iteration counts are rounded. So the same config works on 1280x720 frames
/// (s = 1) and on the paper's 64x36 data frames (s = 0.1, the centre quarter resized by 1/10).

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace clearbag::vision {

/// Every parameter of the classical planners (the paper's values by default, pixel sizes in
/// 1280x720 reference pixels, scaled to the image), with a JSON file form.
struct ClassicalConfig {
  // --- edges (paper: Gaussian blur, Canny, contours) ---
  int gaussian_kernel_px = 7;  ///< Gaussian blur kernel [reference px, odd]; sigma from the size
  double canny_low = 100.0;    ///< Canny hysteresis low threshold [grey levels of gradient]
  double canny_high = 200.0;   ///< Canny hysteresis high threshold [grey levels of gradient]

  // --- ball (paper code: median blur, HSV in-range, erode, dilate, largest contour, circle) ---
  int ball_median_kernel_px = 15;  ///< median blur kernel [reference px, odd]
  std::array<int, 3> ball_hsv_low{9, 50,
                                  50};  ///< lower HSV bound, OpenCV ranges (H 0..179, S, V 0..255)
  std::array<int, 3> ball_hsv_high{50, 255, 255};  ///< upper HSV bound, inclusive
  int ball_erode_iterations = 2;                   ///< 3x3 erosions at reference scale
  int ball_dilate_iterations = 2;                  ///< 3x3 dilations at reference scale
  double ball_min_radius_px = 20.0;  ///< a ball of radius <= this is rejected [reference px]

  // --- choice (paper: perimeter threshold, distance to the ball minus 1.1 x radius) ---
  double min_perimeter_px =
      200.0;  ///< only contours with a longer perimeter qualify [reference px]
  double ball_clearance_factor =
      1.1;                ///< distance is measured from 1.1 x radius off the ball centre
  int max_proposals = 5;  ///< length of the ranked list returned (>= 1)

  // --- resolution ---
  double px_scale = 0.0;  ///< image px per reference px; 0 = automatic (camera model, else width)
  double reference_px_per_m = 2200.0;  ///< scale of the reference frame at the table [px/m]
  int reference_width_px =
      1280;  ///< width of the reference frame [px], used without a camera model

  // --- fast planner (`classical`) ---
  int ball_search_max_width_px = 320;  ///< the ball is searched in a copy reduced by an integer
                                       ///< factor to at most this width [px of the image]

  // --- depth-aware planner (`classical-depth`, the paper's future work) ---
  double depth_window_px =
      40.0;  ///< half-size of the square window around each centroid [reference px]
  double depth_min_valid_m = 0.2;      ///< readings nearer than this are sensor noise [m]
  double depth_max_valid_m = 3.0;      ///< readings farther than this are sensor noise [m]
  double depth_table_quantile = 0.75;  ///< quantile of all valid readings taken as the table depth
  double depth_top_quantile = 0.25;    ///< quantile of a window's readings taken as its top
  int depth_min_window_samples = 3;    ///< fewer valid readings in a window: height unknown
  double depth_full_height_m = 0.03;   ///< a height of this much earns the full depth bonus [m]
  double depth_weight = 1.0;  ///< bonus, in units of ball radii of distance, for full height

  /// Throws ConfigError naming the first bad field, what was expected and what was found.
  void validate() const;
};

/// Reads a config from JSON: every key optional (missing keys keep their default), unknown keys
/// are an error. Throws ConfigError naming the key (core/json_config.hpp). Calls validate().
/// `path` names the object in messages ("planners.border"; "" for a file of its own).
ClassicalConfig classical_config_from_json(const nlohmann::json& j, const std::string& path = "");
/// Writes every field.
nlohmann::json to_json(const ClassicalConfig& config);
/// Reads a JSON file (see classical_config_from_json); throws InputError naming the path.
ClassicalConfig load_classical_config(const std::string& path);

}  // namespace clearbag::vision

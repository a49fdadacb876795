#include "clearbag/vision/classical_config.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/json_config.hpp"

namespace clearbag::vision {

namespace {
template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* expected) {
  std::ostringstream os;
  os << "ClassicalConfig." << field << " must be " << expected << ", got " << value;
  throw ConfigError(os.str());
}

void check_finite_positive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) bad(field, v, "a finite number > 0");
}
void check_finite_nonneg(const char* field, double v) {
  if (!std::isfinite(v) || v < 0.0) bad(field, v, "a finite number >= 0");
}
void check_quantile(const char* field, double v) {
  if (!std::isfinite(v) || v < 0.0 || v > 1.0) bad(field, v, "in [0, 1]");
}
}  // namespace

void ClassicalConfig::validate() const {
  if (gaussian_kernel_px < 1 || gaussian_kernel_px % 2 == 0)
    bad("gaussian_kernel_px", gaussian_kernel_px, "an odd number >= 1");
  check_finite_nonneg("canny_low", canny_low);
  check_finite_nonneg("canny_high", canny_high);
  if (canny_high < canny_low) bad("canny_high", canny_high, ">= canny_low");
  if (ball_median_kernel_px < 1 || ball_median_kernel_px % 2 == 0)
    bad("ball_median_kernel_px", ball_median_kernel_px, "an odd number >= 1");
  const char* low_names[3] = {"ball_hsv_low[0] (H)", "ball_hsv_low[1] (S)", "ball_hsv_low[2] (V)"};
  const char* high_names[3] = {"ball_hsv_high[0] (H)", "ball_hsv_high[1] (S)",
                               "ball_hsv_high[2] (V)"};
  for (int i = 0; i < 3; ++i) {
    const int max = i == 0 ? 179 : 255;
    if (ball_hsv_low[i] < 0 || ball_hsv_low[i] > max)
      bad(low_names[i], ball_hsv_low[i], i == 0 ? "in [0, 179]" : "in [0, 255]");
    if (ball_hsv_high[i] < ball_hsv_low[i] || ball_hsv_high[i] > max)
      bad(high_names[i], ball_hsv_high[i], i == 0 ? "in [low, 179]" : "in [low, 255]");
  }
  if (ball_erode_iterations < 0) bad("ball_erode_iterations", ball_erode_iterations, ">= 0");
  if (ball_dilate_iterations < 0) bad("ball_dilate_iterations", ball_dilate_iterations, ">= 0");
  check_finite_nonneg("ball_min_radius_px", ball_min_radius_px);
  check_finite_nonneg("min_perimeter_px", min_perimeter_px);
  check_finite_nonneg("ball_clearance_factor", ball_clearance_factor);
  if (max_proposals < 1) bad("max_proposals", max_proposals, ">= 1");
  check_finite_nonneg("px_scale", px_scale);
  check_finite_positive("reference_px_per_m", reference_px_per_m);
  if (reference_width_px < 1) bad("reference_width_px", reference_width_px, ">= 1");
  if (ball_search_max_width_px < 16)
    bad("ball_search_max_width_px", ball_search_max_width_px, ">= 16");
  check_finite_nonneg("depth_window_px", depth_window_px);
  check_finite_nonneg("depth_min_valid_m", depth_min_valid_m);
  check_finite_positive("depth_max_valid_m", depth_max_valid_m);
  if (depth_max_valid_m <= depth_min_valid_m)
    bad("depth_max_valid_m", depth_max_valid_m, "> depth_min_valid_m");
  check_quantile("depth_table_quantile", depth_table_quantile);
  check_quantile("depth_top_quantile", depth_top_quantile);
  if (depth_min_window_samples < 1)
    bad("depth_min_window_samples", depth_min_window_samples, ">= 1");
  check_finite_positive("depth_full_height_m", depth_full_height_m);
  check_finite_nonneg("depth_weight", depth_weight);
}

// One list of fields for both directions, so that reading and writing cannot drift apart.
// clang-format off
#define CLEARBAG_CLASSICAL_FIELDS(X) \
  X(gaussian_kernel_px) \
  X(canny_low) \
  X(canny_high) \
  X(ball_median_kernel_px) \
  X(ball_hsv_low) \
  X(ball_hsv_high) \
  X(ball_erode_iterations) \
  X(ball_dilate_iterations) \
  X(ball_min_radius_px) \
  X(min_perimeter_px) \
  X(ball_clearance_factor) \
  X(max_proposals) \
  X(px_scale) \
  X(reference_px_per_m) \
  X(reference_width_px) \
  X(ball_search_max_width_px) \
  X(depth_window_px) \
  X(depth_min_valid_m) \
  X(depth_max_valid_m) \
  X(depth_table_quantile) \
  X(depth_top_quantile) \
  X(depth_min_window_samples) \
  X(depth_full_height_m) \
  X(depth_weight)
// clang-format on

nlohmann::json to_json(const ClassicalConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_CLASSICAL_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  return j;
}

ClassicalConfig classical_config_from_json(const nlohmann::json& j, const std::string& path) {
  ClassicalConfig c;
  detail::read_config_keys(j, path, [&c](const std::string& key, const nlohmann::json& value) {
    CLEARBAG_CLASSICAL_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
    return false;
  });
  c.validate();
  return c;
}

ClassicalConfig load_classical_config(const std::string& path) {
  return detail::load_json_config(
      path, "the classical planner's config file",
      [](const nlohmann::json& j) { return classical_config_from_json(j); });
}

}  // namespace clearbag::vision

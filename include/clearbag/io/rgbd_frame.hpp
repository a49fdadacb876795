#pragma once
/// The RGB-D frame that cameras yield and planners consume.

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "clearbag/core/camera_model.hpp"

namespace clearbag {

/// One colour + depth frame, registered to each other (same size, same pixel grid).
struct RgbdFrame {
  cv::Mat color_bgr;     ///< CV_8UC3, channel order B, G, R
  cv::Mat depth_m;       ///< CV_32FC1, depth along the optical axis [m]; 0 = no reading. May be
                         ///< empty (no depth image at all). Never NaN once validated.
  double stamp_s = 0.0;  ///< acquisition time [s]
  std::string frame_id;  ///< the colour image's optical frame (a ROS header's frame_id), when known
  std::optional<PinholeIntrinsics> intrinsics;      ///< of the colour image, when known
  std::shared_ptr<const CameraModel> camera_model;  ///< pixel -> W mapping, when known

  bool has_depth() const { return !depth_m.empty(); }
  int width() const { return color_bgr.cols; }
  int height() const { return color_bgr.rows; }
};

/// Checks a frame and throws InputError naming `what` (a file or topic) when the colour image is
/// empty or not 8-bit 3-channel, or the depth is not float, not the colour's size, or has NaN or
/// negative values. Infinite depth is treated as an error too.
void validate_frame(const RgbdFrame& frame, const std::string& what);

/// Depth image in millimetres (CV_16UC1, 0 = no reading) to metres (CV_32FC1, 0 = no reading).
cv::Mat depth_mm_to_m(const cv::Mat& depth_mm);
/// Metres (CV_32FC1, 0 or non-finite = no reading) to millimetres (CV_16UC1, rounded, clamped to
/// 65535).
cv::Mat depth_m_to_mm(const cv::Mat& depth_m);

}  // namespace clearbag

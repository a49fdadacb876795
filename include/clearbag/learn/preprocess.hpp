#pragma once
/// Preprocessing shared by training and inference, in one place.
///
/// The networks see 64x36 frames: the paper's data frames, or the centre quarter (the middle half
/// of the width and of the height) of a larger frame resized to 64x36. The input tensor is CHW
/// float with five channels: R, G, B (each (x / 255 - mean) / std), depth ((d - mean) / std,
/// metres, 0 where there is no reading) and a validity mask (1 where depth has a reading, 0 where
/// not), so a missing reading is never confused with 0 m. Colour is transposed from OpenCV's HWC
/// BGR into CHW RGB element by element (the paper's code reshaped without transposing).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag::learn {

inline constexpr int kNetWidth = 64;      ///< network input width [px]
inline constexpr int kNetHeight = 36;     ///< network input height [px]
inline constexpr int kInputChannels = 5;  ///< R, G, B, depth, depth validity

/// Where the network's 64x36 pixels lie in the frame they were cut from: the crop's top-left
/// corner and the size of one network pixel in frame pixels. OpenCV's pixel-centre convention:
/// network pixel centre u maps to u0 + (u + 0.5) * sx - 0.5.
struct CropMap {
  double u0_px = 0, v0_px = 0;  ///< crop corner in the source frame [px]
  double sx = 1, sy = 1;        ///< source pixels per network pixel

  /// Network pixel [px at 64x36] to source-frame pixel [px].
  Eigen::Vector2d to_source(const Eigen::Vector2d& uv_net) const;
  /// Source-frame pixel [px] to network pixel [px at 64x36].
  Eigen::Vector2d to_net(const Eigen::Vector2d& uv_source) const;
};

/// A frame at network size plus how it maps back to the frame it came from.
struct NetFrame {
  cv::Mat color_bgr;  ///< CV_8UC3, 36 rows x 64 columns
  cv::Mat
      depth_m;  ///< CV_32FC1, 36 x 64, metres, 0 = no reading (always present; all 0 without depth)
  CropMap map;  ///< identity for frames that were already 64x36
};

/// Brings any validated frame to network size. 64x36 frames are used as they are; larger ones are
/// cropped to their centre quarter and resized with area averaging (depth averages valid readings
/// only; a network pixel with fewer than half its source pixels valid has no reading). Throws
/// InputError naming `what` for frames that fail validate_frame() or are smaller than 64x36 but not
/// exactly it.
NetFrame to_net_frame(const RgbdFrame& frame, const std::string& what = "frame");

/// Normalisation statistics, computed on the training frames and saved in the model file.
struct NormStats {
  std::array<float, 3> mean_rgb{0.5f, 0.5f, 0.5f};    ///< colour means on [0, 1], order R, G, B
  std::array<float, 3> std_rgb{0.25f, 0.25f, 0.25f};  ///< colour standard deviations on [0, 1]
  float depth_mean_m = 0.f;                           ///< mean of the valid depth readings [m]
  float depth_std_m = 1.f;  ///< their standard deviation [m] (1 when there are none)
};

/// Statistics of a set of network-size frames (standard deviations floored at 1e-3).
NormStats compute_norm_stats(const std::vector<NetFrame>& frames);

/// The network input: kInputChannels x 36 x 64 floats, CHW, channels R, G, B, depth, validity.
std::vector<float> make_input_chw(const NetFrame& frame, const NormStats& stats);
/// The same written to `out` (kInputChannels * 36 * 64 floats), without allocating.
void write_input_chw(const NetFrame& frame, const NormStats& stats, float* out);

}  // namespace clearbag::learn

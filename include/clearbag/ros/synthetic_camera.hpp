#pragma once
/// A synthetic RGB-D camera for the stand-in sim node and the ROS tests: module vision's synthetic
/// scene (translucent film with creases and the paper's ball marker, shifted by the seed), with
/// pinhole intrinsics at the paper's scale of 22 px/cm at the table for a 1280x720 image. A still
/// image with realistic sizes and formats, not a simulation of clear plastic.

#include "clearbag/io/camera.hpp"

namespace clearbag::ros {

/// Settings of the synthetic camera the kinematic sim node publishes.
struct SyntheticCameraConfig {
  int width_px = 1280, height_px = 720;  ///< [px] (>= 16)
  double rate_hz = 30.0;                 ///< stamps advance by 1 / rate_hz per frame [Hz]
  double start_stamp_s = 0.0;            ///< stamp of the first frame [s]
  double table_depth_m = 0.615;          ///< camera-to-table distance along the optical axis [m]
  int seed = 0;                          ///< places the blob
};

class SyntheticCamera final : public Camera {
 public:
  explicit SyntheticCamera(SyntheticCameraConfig config);
  /// Always a frame (the stream never ends).
  std::optional<RgbdFrame> next_frame() override;
  std::string name() const override { return "synthetic"; }
  /// Intrinsics of the frames.
  const PinholeIntrinsics& intrinsics() const { return K_; }
  /// The frame with the given stamp (shares the cached images: do not modify them).
  RgbdFrame frame_at(double stamp_s) const;

 private:
  SyntheticCameraConfig config_;
  PinholeIntrinsics K_;
  cv::Mat color_, depth_m_;
  long long index_ = 0;
};

}  // namespace clearbag::ros

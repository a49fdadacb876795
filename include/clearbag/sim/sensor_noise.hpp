#pragma once
/// The RGB-D sensor noise of the simulated camera: fresh colour noise, depth noise and depth
/// dropout on every frame, drawn fast enough for a 30 Hz stream (no per-frame allocation of noise
/// fields). Used by sim::SimCamera in both its modes.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag::sim {

/// Noise levels. validate() throws ConfigError naming the field.
struct SensorNoiseConfig {
  double color_sigma = 3.0;      ///< per-frame colour noise std [grey levels]
  double depth_sigma_m = 0.004;  ///< per-frame depth noise std [m]
  double depth_dropout = 0.15;   ///< extra share of depth readings dropped per frame, [0, 1]
  void validate() const;
};

/// Size of the quantile tables of the sensor noise (16-bit draws).
inline constexpr int kNoiseTableSize = 65536;

/// What the sensor noise keeps between frames: the normal-quantile tables scaled to the config's
/// sigmas (rebuilt only when a sigma changes), so a 30 Hz stream allocates and draws no fields.
struct SensorNoiseBuffers {
  std::vector<std::int16_t> color_table;  ///< round(sigma_c * z_k) [grey levels]
  std::vector<float> depth_table;         ///< sigma_d * z_k [m]
  /// z_k = Phi^-1((k + 0.5) / 65536), the standard normal quantiles of 65536 equal-probability
  /// bins.
  void prepare(double color_sigma, double depth_sigma_m);

 private:
  double color_sigma_ = -1.0, depth_sigma_m_ = -1.0;
};

/// The frame b (colour CV_8UC3, depth CV_32FC1 in m or empty) with fresh sensor noise: colour
/// saturate(b + round(N(0, color_sigma))) per channel, depth max(b + N(0, depth_sigma_m), 0) where
/// b > 0 and a uniform draw >= depth_dropout, else 0 (invalid). Every frame takes 64 bits from rng
/// (two draws) to seed its own xoshiro256** stream; each colour channel takes 16 fresh bits of it,
/// each depth pixel 32 (16 for the noise, 16 for the dropout); a normal draw is the quantile
/// table's entry at the 16-bit index (normals with 65536 equal-probability levels, |z| <= 4.33).
/// So the noise is a function of rng's state alone, independent between pixels and frames (tests:
/// SensorNoise.*). Returns fresh images (stamp, intrinsics, camera model of b). Throws InputError
/// for other image types.
RgbdFrame with_sensor_noise(const RgbdFrame& b, const SensorNoiseConfig& config, cv::RNG& rng,
                            SensorNoiseBuffers& buffers);

}  // namespace clearbag::sim

#include "clearbag/ros/synthetic_camera.hpp"

#include <random>

#include "clearbag/core/errors.hpp"
#include "clearbag/vision/synthetic.hpp"

namespace clearbag::ros {

SyntheticCamera::SyntheticCamera(SyntheticCameraConfig config) : config_(config) {
  if (config_.width_px < 16 || config_.height_px < 16)
    throw ConfigError("SyntheticCameraConfig.width_px/height_px: expected >= 16 px");
  if (!(config_.rate_hz > 0)) throw ConfigError("SyntheticCameraConfig.rate_hz: expected > 0 Hz");
  if (!(config_.table_depth_m > 0))
    throw ConfigError("SyntheticCameraConfig.table_depth_m: expected > 0 m");
  const int w = config_.width_px, h = config_.height_px;
  // The scene of module vision (bag film, creases, the paper's ball marker), scaled to the size
  // and shifted by the seed.
  vision::SyntheticScene scene = vision::SyntheticScene{}.scaled(w / 1280.0);
  scene.width_px = w;
  scene.height_px = h;
  scene.table_depth_m = config_.table_depth_m;
  scene.seed = static_cast<unsigned>(config_.seed) + 7u;
  std::mt19937 rng(static_cast<unsigned>(config_.seed));
  std::uniform_real_distribution<double> shift(-0.05, 0.05);
  if (config_.seed != 0) {
    const Eigen::Vector2d d(shift(rng) * w, shift(rng) * h);
    scene.ball_centre_px += d;
    for (auto& c : scene.creases) c.centre_px += d;
  }
  const RgbdFrame f = vision::draw_synthetic_frame(scene);
  color_ = f.color_bgr;
  depth_m_ = f.depth_m;
  // The paper's scale (2200 px/m at the table) for a 1280-wide image; proportional otherwise.
  const double focal = 2200.0 * config_.table_depth_m * w / 1280.0;
  K_ = PinholeIntrinsics{focal, focal, 0.5 * (w - 1), 0.5 * (h - 1), w, h};
}

RgbdFrame SyntheticCamera::frame_at(double stamp_s) const {
  RgbdFrame f;
  f.color_bgr = color_;
  f.depth_m = depth_m_;
  f.stamp_s = stamp_s;
  f.intrinsics = K_;
  return f;
}

std::optional<RgbdFrame> SyntheticCamera::next_frame() {
  RgbdFrame f = frame_at(config_.start_stamp_s + static_cast<double>(index_++) / config_.rate_hz);
  f.color_bgr = f.color_bgr.clone();
  f.depth_m = f.depth_m.clone();
  return f;
}

}  // namespace clearbag::ros

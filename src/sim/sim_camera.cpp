#include "clearbag/sim/sim_camera.hpp"

#include <chrono>
#include <cmath>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

void SimCameraConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("SimCameraConfig." + what); };
  if (!(render_period_s >= 0) || !std::isfinite(render_period_s))
    bad("render_period_s: expected >= 0 s");
  if (settled_renders < 1 || settled_renders > 64)
    bad("settled_renders: expected 1..64, got " + std::to_string(settled_renders));
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz)) bad("frame_rate_hz: expected > 0 Hz");
  noise.validate();
}

SimCamera::SimCamera(Mode mode, const World& world, Renderer& renderer,
                     const SimCameraConfig& config, std::uint64_t seed)
    : mode_(mode),
      world_(world),
      renderer_(&renderer),
      config_((config.validate(), config)),
      seed_(seed),
      rng_(mode == Mode::kLive ? seed * 31 + 7 : ((seed * 7919 + 17) | 1)) {
  if (mode_ == Mode::kSettled) {
    for (int k = 0; k < config_.settled_renders; ++k) settled_.push_back(render(k, 0.0));
    renderer_ = nullptr;
  }
}

RgbdFrame SimCamera::render(std::uint64_t k, double stamp_s) {
  const auto t0 = std::chrono::steady_clock::now();
  const RenderedFrame r = renderer_->render(seed_ * 1000003 + k);
  render_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RgbdFrame f;
  f.color_bgr = r.color_bgr;
  f.depth_m = r.depth_sensor_m;
  f.stamp_s = stamp_s;
  f.intrinsics = camera_intrinsics(world_.config().camera);
  f.camera_model = world_.camera_model();
  return f;
}

std::optional<RgbdFrame> SimCamera::next_frame() {
  if (mode_ == Mode::kSettled) {
    const RgbdFrame& b = settled_[count_ % settled_.size()];
    RgbdFrame f = with_sensor_noise(b, config_.noise, rng_, noise_);
    f.stamp_s = static_cast<double>(count_) * (1.0 / config_.frame_rate_hz);
    ++count_;
    return f;
  }
  if (world_.status().unstable) return std::nullopt;
  const double t = world_.time_s();
  if (!last_ || t + 1e-9 >= next_render_s_) {
    last_ = render(count_++, t);
    next_render_s_ = t + config_.render_period_s;
    if (config_.render_period_s <= 0) return last_;  // every frame a render of its own
  }
  RgbdFrame f = with_sensor_noise(*last_, config_.noise, rng_, noise_);
  f.stamp_s = t;
  return f;
}

}  // namespace clearbag::sim

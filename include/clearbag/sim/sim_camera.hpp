#pragma once
/// The simulated RealSense: the one Camera of the MuJoCo world, used by the in-process trials, the
/// ROS sim node and the tests. Two modes:
///  - live: the world rendered as it is (physics running) every render_period_s of sim time, the
///    frames in between the latest render with fresh sensor noise; stamped with the world's time.
///    Called at the same world times in the same world it returns the same frames bit for bit.
///  - settled: `settled_renders` renders of the world made at construction (a settled bag that
///    does not move), served in turn with fresh sensor noise, stamped k / frame_rate_hz. The
///    renderer is needed only while constructing.
/// Render seeds are seed * 1000003 + k; the noise streams are seeded from the seed (live:
/// seed * 31 + 7; settled: seed * 7919 + 17, odd).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/camera.hpp"
#include "clearbag/sim/sensor_noise.hpp"

namespace clearbag::sim {

class World;
class Renderer;

/// Settings of the simulated camera. validate() throws ConfigError naming the field.
struct SimCameraConfig {
  /// Live: a new render every this many seconds of sim time; 0 renders every frame (~0.7 s wall
  /// each here) [s].
  double render_period_s = 0.5;
  int settled_renders = 2;      ///< settled: distinct renders of the scene, 1..64
  double frame_rate_hz = 30.0;  ///< settled: the frame stamps' rate [Hz]
  SensorNoiseConfig noise;
  void validate() const;
};

class SimCamera final : public Camera {
 public:
  enum class Mode { kLive, kSettled };
  /// world (and, live, renderer) must outlive the camera. Throws ConfigError for a bad config.
  SimCamera(Mode mode, const World& world, Renderer& renderer, const SimCameraConfig& config,
            std::uint64_t seed);
  /// Live: nullopt once the world is unstable. Settled: always a frame.
  std::optional<RgbdFrame> next_frame() override;
  std::string name() const override {
    return mode_ == Mode::kLive ? "mujoco-rgbd" : "settled-scene";
  }
  /// Wall time spent rendering so far [s].
  double render_wall_s() const { return render_wall_s_; }

 private:
  RgbdFrame render(std::uint64_t k, double stamp_s);

  Mode mode_;
  const World& world_;
  Renderer* renderer_;  ///< live only (settled: null after construction)
  SimCameraConfig config_;
  std::uint64_t seed_;
  cv::RNG rng_;
  SensorNoiseBuffers noise_;
  std::vector<RgbdFrame> settled_;
  std::optional<RgbdFrame> last_;
  double next_render_s_ = 0.0;
  std::uint64_t count_ = 0;
  double render_wall_s_ = 0.0;
};

}  // namespace clearbag::sim

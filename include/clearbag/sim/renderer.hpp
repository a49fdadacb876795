#pragma once
/// Offscreen RGB-D rendering of the simulated world (EGL surfaceless + MuJoCo), the film drawn on
/// the CPU over MuJoCo's scene (MuJoCo 2.2.2 cannot render translucent film with depth), and a
/// RealSense-like depth model.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/camera.hpp"
#include "clearbag/sim/film_look.hpp"
#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

/// Ground-truth classes of seg images.
enum SegClass : std::uint8_t {
  kSegTable = 0,
  kSegMat = 1,
  kSegBall = 2,
  kSegFilm = 3,
  kSegRobot = 4
};

/// One rendered camera frame: colour, true and sensor depth, segmentation.
struct RenderedFrame {
  cv::Mat color_bgr;       ///< CV_8UC3, camera size
  cv::Mat depth_true_m;    ///< CV_32FC1 true depth along the optical axis [m] (film included)
  cv::Mat depth_sensor_m;  ///< CV_32FC1 what a RealSense would read [m], 0 = no reading
  cv::Mat seg;             ///< CV_8UC1 SegClass per pixel (film in front of what it covers)
  cv::Mat seg_scene;       ///< CV_8UC1 SegClass of the scene behind the film (the ball through it)
};

/// Renders one World's camera. Owns an EGL context and MuJoCo's render context; not thread-safe.
class Renderer {
 public:
  /// Renders with the world's own look (world.config().look, the system configuration's
  /// `sim.look`). Throws std::runtime_error when no EGL display/context can be made.
  explicit Renderer(const World& world);
  /// Renders with another look (a look tried beside the configured one: `lab realism --look`).
  /// Throws ConfigError for an invalid look, std::runtime_error as above.
  Renderer(const World& world, const FilmLook& look);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  /// Renders the world's current state. `noise_seed` drives the lighting jitter, crinkle phase and
  /// sensor noise (same seed, same state -> same frame).
  RenderedFrame render(std::uint64_t noise_seed);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clearbag::sim

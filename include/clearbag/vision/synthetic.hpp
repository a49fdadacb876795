#pragma once
/// A synthetic bag-and-ball frame that the repo draws itself: a teal mat, an orange ball, a soft
/// translucent patch of film and bright creases (long lines at known angles). Used by the tests,
/// the benchmarks and `clearbag detect --example`.

#include <Eigen/Core>
#include <vector>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag::vision {

/// One crease: a bright line on the film, optionally raised above the table.
struct SyntheticCrease {
  Eigen::Vector2d centre_px{760.0, 380.0};  ///< centre of the line [px]
  double theta_image_rad = 1.0;             ///< direction, counter-clockwise on screen from u [rad]
  double length_px = 260.0;                 ///< [px]
  double width_px = 7.0;                    ///< [px]
  double height_m = 0.03;  ///< how far the film around it is raised above the table [m]
};

/// The scene a synthetic frame draws: image size, ball, film patch and creases.
struct SyntheticScene {
  int width_px = 1280;  ///< image size [px]
  int height_px = 720;
  Eigen::Vector2d ball_centre_px{600.0, 360.0};  ///< [px]
  double ball_radius_px = 45.0;                  ///< [px]
  bool draw_ball = true;
  std::vector<SyntheticCrease> creases{SyntheticCrease{}};
  bool draw_film = true;                 ///< soft-edged translucent film around ball and creases
  double table_depth_m = 0.5;            ///< depth of the mat [m]
  double missing_depth_fraction = 0.85;  ///< share of film pixels without a depth reading
  double noise_grey_levels = 2.0;        ///< std-dev of the colour noise
  unsigned seed = 7;                     ///< for the depth dropout and the noise

  /// The scene at another image size: every pixel field times factor, size rounded.
  SyntheticScene scaled(double factor) const;
};

/// Draws the scene: colour (BGR8) and depth (metres, 0 = dropout on the film); no camera model.
RgbdFrame draw_synthetic_frame(const SyntheticScene& scene);

}  // namespace clearbag::vision

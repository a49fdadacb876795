#pragma once
/// The ChArUco calibration board: drawing it (for printing, and for the simulated board's texture)
/// and finding its corners in an image (OpenCV's aruco module, libopencv-contrib-dev).

#include <opencv2/core.hpp>
#include <optional>

#include "clearbag/calib/hand_eye.hpp"

namespace clearbag::calib {

/// A ChArUco board: squares_x x squares_y chessboard squares with ArUco markers of dictionary
/// DICT_5X5_100 in the white ones. Board frame B: OpenCV's (corners at z = 0).
struct CharucoBoardSpec {
  int squares_x = 7, squares_y = 5;  ///< [-]
  double square_m = 0.025;           ///< square side [m]
  double marker_m = 0.018;           ///< marker side [m], < square_m
  void validate() const;             ///< throws ConfigError naming the field
  double width_m() const { return squares_x * square_m; }
  double height_m() const { return squares_y * square_m; }
};

/// The board as an 8-bit grey image, px_per_square pixels per square and no margin: the image's
/// extent is exactly the board's (width_m() x height_m()).
cv::Mat draw_charuco_board(const CharucoBoardSpec& spec, int px_per_square);

/// The ChArUco corners found in a colour or grey image (sub-pixel), with their positions in B;
/// nullopt when fewer than 4 are found. K (with its distortion) helps the interpolation.
std::optional<BoardObservation> detect_charuco(const cv::Mat& image, const CharucoBoardSpec& spec,
                                               const PinholeIntrinsics& K);

}  // namespace clearbag::calib

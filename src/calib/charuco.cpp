#include "clearbag/calib/charuco.hpp"

#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::calib {
namespace {

cv::Ptr<cv::aruco::CharucoBoard> make_board(const CharucoBoardSpec& s) {
  s.validate();
  return cv::aruco::CharucoBoard::create(
      s.squares_x, s.squares_y, static_cast<float>(s.square_m), static_cast<float>(s.marker_m),
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100));
}

}  // namespace

void CharucoBoardSpec::validate() const {
  if (squares_x < 3 || squares_y < 3)
    throw ConfigError("CharucoBoardSpec: squares_x and squares_y must be >= 3");
  if (squares_x * squares_y / 2 > 100)
    throw ConfigError("CharucoBoardSpec: more markers than DICT_5X5_100 holds (100)");
  if (!(square_m > 0) || !std::isfinite(square_m))
    throw ConfigError("CharucoBoardSpec.square_m must be > 0 m");
  if (!(marker_m > 0 && marker_m < square_m))
    throw ConfigError("CharucoBoardSpec.marker_m must be in (0, square_m)");
}

cv::Mat draw_charuco_board(const CharucoBoardSpec& spec, int px_per_square) {
  if (px_per_square < 8) throw InputError("draw_charuco_board: px_per_square must be >= 8");
  cv::Mat img;
  make_board(spec)->draw(cv::Size(spec.squares_x * px_per_square, spec.squares_y * px_per_square),
                         img, 0, 1);
  return img;
}

std::optional<BoardObservation> detect_charuco(const cv::Mat& image, const CharucoBoardSpec& spec,
                                               const PinholeIntrinsics& K) {
  if (image.empty()) return std::nullopt;
  const auto board = make_board(spec);
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(grey, board->dictionary, marker_corners, marker_ids);
  if (marker_ids.size() < 2) return std::nullopt;
  const cv::Mat Kmat = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Mat D(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) D.at<double>(i) = K.distortion[i];
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids, Kmat,
                                       D);
  if (ids.size() < 4) return std::nullopt;
  BoardObservation obs;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const cv::Point3f& p = board->chessboardCorners.at(static_cast<std::size_t>(ids[i]));
    obs.p_B.emplace_back(p.x, p.y, p.z);
    // aruco's sub-pixel corners sit half a pixel right of and below the pixel-centre convention
    // clearbag uses (pixel centres at integers, camera_model.hpp): on a drawn board their mean
    // offset is (+0.50, +0.50) px (Charuco.FindsTheCornersOfTheDrawnBoardAtTheirPositions), and a
    // simulated calibration without this shift tilts the camera by about 0.5 px / f.
    obs.uv_px.emplace_back(corners[i].x - 0.5, corners[i].y - 0.5);
  }
  return obs;
}

}  // namespace clearbag::calib

#include "clearbag/learn/edge_angle.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::learn {

EdgeField edge_field(const cv::Mat& color_bgr, double sigma_px) {
  if (color_bgr.empty() || color_bgr.type() != CV_8UC3)
    throw InputError("edge_field: expected a non-empty CV_8UC3 BGR frame");
  if (!(sigma_px > 0 && sigma_px < 50))
    throw InputError("edge_field: sigma_px must be in (0, 50), got " + std::to_string(sigma_px));
  cv::Mat bgr;
  color_bgr.convertTo(bgr, CV_32FC3);
  cv::Mat ch[3];
  cv::split(bgr, ch);
  const cv::Mat green = ch[1] - 0.5f * (ch[0] + ch[2]);
  cv::Mat gx, gy;
  cv::Sobel(green, gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(green, gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  EdgeField f;
  const cv::Size k(0, 0);
  cv::GaussianBlur(gx.mul(gx), f.jxx, k, sigma_px, sigma_px, cv::BORDER_REPLICATE);
  cv::GaussianBlur(gy.mul(gy), f.jyy, k, sigma_px, sigma_px, cv::BORDER_REPLICATE);
  cv::GaussianBlur(gx.mul(gy), f.jxy, k, sigma_px, sigma_px, cv::BORDER_REPLICATE);
  return f;
}

std::optional<double> edge_tangent_rad(const EdgeField& f, const Eigen::Vector2d& uv_px,
                                       double min_energy) {
  if (f.jxx.empty() || !uv_px.allFinite()) return std::nullopt;
  const int u = std::clamp(int(std::lround(uv_px.x())), 0, f.jxx.cols - 1);
  const int v = std::clamp(int(std::lround(uv_px.y())), 0, f.jxx.rows - 1);
  const double xx = f.jxx.at<float>(v, u), yy = f.jyy.at<float>(v, u), xy = f.jxy.at<float>(v, u);
  if (!(xx + yy >= min_energy)) return std::nullopt;
  // Dominant gradient direction in pixel coordinates (y down); the edge runs across it.
  const double phi_px = 0.5 * std::atan2(2.0 * xy, xx - yy);
  // Pixel angle a has screen angle -a (y flipped).
  return wrap_half_turn(-(phi_px + 0.5 * kPi));
}

}  // namespace clearbag::learn

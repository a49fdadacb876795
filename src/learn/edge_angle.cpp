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

Eigen::Vector2d snap_to_edge(const EdgeField& f, const Eigen::Vector2d& uv_px, double radius_px,
                             double min_energy) {
  if (f.jxx.empty() || !uv_px.allFinite() || !(radius_px > 0)) return uv_px;
  const int u0 = std::clamp(int(std::lround(uv_px.x())), 0, f.jxx.cols - 1);
  const int v0 = std::clamp(int(std::lround(uv_px.y())), 0, f.jxx.rows - 1);
  const int r = int(std::ceil(radius_px));
  double best = min_energy, best_d2 = 0;
  Eigen::Vector2d out = uv_px;
  for (int v = std::max(0, v0 - r); v <= std::min(f.jxx.rows - 1, v0 + r); ++v)
    for (int u = std::max(0, u0 - r); u <= std::min(f.jxx.cols - 1, u0 + r); ++u) {
      const double d2 = double(u - u0) * (u - u0) + double(v - v0) * (v - v0);
      if (d2 > radius_px * radius_px) continue;
      const double e = f.jxx.at<float>(v, u) + f.jyy.at<float>(v, u);
      if (e > best || (e == best && out != uv_px && d2 < best_d2)) {
        best = e;
        best_d2 = d2;
        out = Eigen::Vector2d(u, v);
      }
    }
  return out;
}

}  // namespace clearbag::learn

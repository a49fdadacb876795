#include "clearbag/sim/texture_stats.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

cv::Mat to_pipeline_frame(const cv::Mat& full, cv::Size size) {
  if (full.empty() || size.width <= 0 || size.height <= 0)
    throw InputError("to_pipeline_frame: empty frame or size");
  const cv::Rect roi(full.cols / 4, full.rows / 4, full.cols / 2, full.rows / 2);
  cv::Mat out;
  cv::resize(full(roi), out, size, 0, 0, cv::INTER_LINEAR);
  return out;
}

cv::Mat grey_levels(const cv::Mat& frame) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 3 && frame.channels() != 1))
    throw InputError("grey_levels: expected an 8-bit BGR or grey frame");
  cv::Mat grey, out;
  if (frame.channels() == 3)
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else
    grey = frame;
  grey.convertTo(out, CV_32F);
  return out;
}

cv::Mat high_band(const cv::Mat& grey) {
  if (grey.type() != CV_32FC1) throw InputError("high_band: expected CV_32FC1 grey levels");
  cv::Mat spec;
  cv::dft(grey, spec, cv::DFT_COMPLEX_OUTPUT);
  const int W = grey.cols, H = grey.rows;
  for (int y = 0; y < H; ++y) {
    // Signed frequency of DFT index k of n samples: k / n for k <= n / 2, else (k - n) / n.
    const double fy = (y <= H / 2 ? y : y - H) / double(H);
    auto* row = spec.ptr<cv::Vec2f>(y);
    for (int x = 0; x < W; ++x) {
      const double fx = (x <= W / 2 ? x : x - W) / double(W);
      if (fx * fx + fy * fy <= 0.25 * 0.25) row[x] = cv::Vec2f(0, 0);
    }
  }
  cv::Mat out;
  cv::idft(spec, out, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  return out;
}

double TextureSums::high_band_share() const {
  return total_energy > 0 ? high_energy / total_energy : 0.0;
}
double TextureSums::mean_abs_laplacian() const { return pixels > 0 ? abs_laplacian / pixels : 0.0; }
OrientationHist TextureSums::orientation_hist() const {
  double sum = 0;
  for (double v : orientation) sum += v;
  OrientationHist h{};
  if (sum > 0)
    for (int k = 0; k < kOrientationBins; ++k) h[k] = orientation[k] / sum;
  return h;
}
TextureSums& TextureSums::operator+=(const TextureSums& o) {
  pixels += o.pixels;
  high_energy += o.high_energy;
  total_energy += o.total_energy;
  abs_laplacian += o.abs_laplacian;
  for (int k = 0; k < kOrientationBins; ++k) orientation[k] += o.orientation[k];
  return *this;
}

TextureSums texture_sums(const cv::Mat& grey, const cv::Mat& mask) {
  if (grey.type() != CV_32FC1) throw InputError("texture_sums: expected CV_32FC1 grey levels");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != grey.size()))
    throw InputError("texture_sums: the mask must be CV_8UC1 of the frame's size");
  // The region's own spectrum: the pixels outside it set to its mean, so that the steps at its
  // boundary to other regions do not count (with the whole frame's high band, ringing from the
  // film's edges put more "high band" on the smooth mat than the mat's own variance).
  const double mean = cv::mean(grey, mask)[0];
  cv::Mat own = grey;
  if (!mask.empty()) {
    own = cv::Mat(grey.size(), CV_32F, cv::Scalar(mean));
    grey.copyTo(own, mask);
  }
  const cv::Mat hb = high_band(own);
  cv::Mat lap, gx, gy;
  cv::Laplacian(grey, lap, CV_32F, 1);
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  TextureSums s;
  for (int v = 0; v < grey.rows; ++v) {
    const float* l = lap.ptr<float>(v);
    const float* ax = gx.ptr<float>(v);
    const float* ay = gy.ptr<float>(v);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(v);
    for (int u = 0; u < grey.cols; ++u) {
      if (m && !m[u]) continue;
      s.pixels += 1;
      s.abs_laplacian += std::abs(l[u]);
      const double mag = std::hypot(ax[u], ay[u]);
      if (mag <= 0) continue;
      double a = std::atan2(double(ay[u]), double(ax[u]));
      if (a < 0) a += M_PI;
      if (a >= M_PI) a -= M_PI;  // atan2 gives pi for (-x, +0): the same undirected angle as 0
      const int bin = std::min(kOrientationBins - 1, static_cast<int>(a / M_PI * kOrientationBins));
      s.orientation[bin] += mag;
    }
  }
  // Parseval over the filled frame: the region's deviation energy and its high band (ringing
  // outside the region included, so the share is that of the region's own spectrum, <= 1).
  for (int v = 0; v < grey.rows; ++v) {
    const float* g = own.ptr<float>(v);
    const float* h = hb.ptr<float>(v);
    for (int u = 0; u < grey.cols; ++u) {
      s.high_energy += double(h[u]) * h[u];
      s.total_energy += (g[u] - mean) * (g[u] - mean);
    }
  }
  return s;
}

double orientation_distance(const OrientationHist& a, const OrientationHist& b) {
  double sa = 0, sb = 0, bc = 0;
  for (int k = 0; k < kOrientationBins; ++k) {
    sa += a[k];
    sb += b[k];
  }
  if (sa <= 0 || sb <= 0) return 1.0;
  for (int k = 0; k < kOrientationBins; ++k) bc += std::sqrt(a[k] / sa * b[k] / sb);
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  const double hi = *mid;
  if (values.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(values.begin(), mid));
}

double frame_noise_sd(const cv::Mat& grey_a, const cv::Mat& grey_b, const cv::Mat& mask) {
  if (grey_a.size() != grey_b.size() || grey_a.size() != mask.size() || grey_a.type() != CV_32F ||
      grey_b.type() != CV_32F || mask.type() != CV_8U)
    throw InputError("frame_noise_sd: two CV_32F grey frames and a CV_8U mask of one size");
  std::vector<double> d;
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u)
      if (mask.at<std::uint8_t>(v, u))
        d.push_back(static_cast<double>(grey_b.at<float>(v, u)) - grey_a.at<float>(v, u));
  if (static_cast<int>(d.size()) < kMinNoisePixels) return std::nan("");
  if (std::all_of(d.begin(), d.end(), [](double x) { return x == 0; })) return std::nan("");
  const double m = median(d);
  for (double& x : d) x = std::abs(x - m);
  return 1.4826 * median(d) / std::sqrt(2.0);
}

PlannerViewSums& PlannerViewSums::operator+=(const PlannerViewSums& o) {
  frames += o.frames;
  edge_pixels += o.edge_pixels;
  pixels += o.pixels;
  long_contours += o.long_contours;
  long_length_ref_px += o.long_length_ref_px;
  with_ball += o.with_ball;
  ball_distance_radii += o.ball_distance_radii;
  on_outline += o.on_outline;
  with_outline += o.with_outline;
  frames_with_ball += o.frames_with_ball;
  ball_radius_ref_px += o.ball_radius_ref_px;
  return *this;
}

PlannerViewSums planner_view_sums(const PlannerViewInput& in, double min_perimeter_ref_px) {
  if (in.perimeters_px.size() != in.contours.size() || in.centroids_px.size() != in.contours.size())
    throw InputError("planner_view_sums: one perimeter and centroid per contour expected");
  if (!(in.px_scale > 0)) throw InputError("planner_view_sums: px_scale must be positive");
  PlannerViewSums s;
  s.frames = 1;
  if (!in.edges.empty()) {
    s.edge_pixels = cv::countNonZero(in.edges);
    s.pixels = static_cast<double>(in.edges.total());
  }
  if (in.has_ball && in.ball_radius_px > 0) {
    s.frames_with_ball = 1;
    s.ball_radius_ref_px = in.ball_radius_px / in.px_scale;
  }
  for (std::size_t k = 0; k < in.contours.size(); ++k) {
    const double per_ref = in.perimeters_px[k] / in.px_scale;
    if (in.perimeters_px[k] < 0 || per_ref <= min_perimeter_ref_px) continue;
    ++s.long_contours;
    s.long_length_ref_px += per_ref;
    if (in.has_ball && in.ball_radius_px > 0) {
      ++s.with_ball;
      s.ball_distance_radii += (in.centroids_px[k] - in.ball_centre_px).norm() / in.ball_radius_px;
    }
    if (!in.outline_band.empty() && !in.contours[k].empty()) {
      ++s.with_outline;
      int inside = 0;
      for (const auto& p : in.contours[k]) inside += in.outline_band.at<std::uint8_t>(p) != 0;
      s.on_outline += 2 * inside >= static_cast<int>(in.contours[k].size());
    }
  }
  return s;
}

}  // namespace clearbag::sim

#include "clearbag/learn/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::learn {

Eigen::Vector2d CropMap::to_source(const Eigen::Vector2d& uv_net) const {
  return {u0_px + (uv_net.x() + 0.5) * sx - 0.5, v0_px + (uv_net.y() + 0.5) * sy - 0.5};
}

Eigen::Vector2d CropMap::to_net(const Eigen::Vector2d& uv_source) const {
  return {(uv_source.x() - u0_px + 0.5) / sx - 0.5, (uv_source.y() - v0_px + 0.5) / sy - 0.5};
}

NetFrame to_net_frame(const RgbdFrame& frame, const std::string& what) {
  validate_frame(frame, what);
  const int w = frame.width(), h = frame.height();
  NetFrame out;
  if (w == kNetWidth && h == kNetHeight) {
    out.color_bgr = frame.color_bgr.clone();
    out.depth_m = frame.has_depth() ? frame.depth_m.clone()
                                    : cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
    return out;
  }
  if (w < 2 * kNetWidth || h < 2 * kNetHeight)
    throw InputError(
        what + ": frame is " + std::to_string(w) + "x" + std::to_string(h) +
        "; expected 64x36 (a data frame) or at least 128x72 (a full frame whose centre "
        "quarter is resized to 64x36)");
  // Centre quarter: the middle half of the width and of the height.
  const int cw = w / 2, ch = h / 2, u0 = (w - cw) / 2, v0 = (h - ch) / 2;
  const cv::Rect roi(u0, v0, cw, ch);
  out.map.u0_px = u0;
  out.map.v0_px = v0;
  out.map.sx = double(cw) / kNetWidth;
  out.map.sy = double(ch) / kNetHeight;
  cv::resize(frame.color_bgr(roi), out.color_bgr, cv::Size(kNetWidth, kNetHeight), 0, 0,
             cv::INTER_AREA);
  if (!frame.has_depth()) {
    out.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
    return out;
  }
  // Average valid readings only: resize(depth * valid) / resize(valid).
  cv::Mat d = frame.depth_m(roi).clone();
  cv::Mat valid = cv::Mat(d > 0.f) / 255;  // CV_8U 0/1
  cv::Mat valid_f;
  valid.convertTo(valid_f, CV_32F);
  cv::Mat sum_d, frac;
  cv::resize(d, sum_d, cv::Size(kNetWidth, kNetHeight), 0, 0, cv::INTER_AREA);
  cv::resize(valid_f, frac, cv::Size(kNetWidth, kNetHeight), 0, 0, cv::INTER_AREA);
  out.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
  for (int v = 0; v < kNetHeight; ++v)
    for (int u = 0; u < kNetWidth; ++u) {
      const float f = frac.at<float>(v, u);
      if (f >= 0.5f) out.depth_m.at<float>(v, u) = sum_d.at<float>(v, u) / f;
    }
  return out;
}

NormStats compute_norm_stats(const std::vector<NetFrame>& frames) {
  NormStats s;
  if (frames.empty()) return s;
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0}, dsum = 0, dsq = 0;
  std::size_t n = 0, nd = 0;
  for (const NetFrame& f : frames) {
    for (int v = 0; v < f.color_bgr.rows; ++v)
      for (int u = 0; u < f.color_bgr.cols; ++u) {
        const cv::Vec3b c = f.color_bgr.at<cv::Vec3b>(v, u);
        for (int k = 0; k < 3; ++k) {  // k: R, G, B  <- BGR index 2 - k
          const double x = c[2 - k] / 255.0;
          sum[k] += x;
          sq[k] += x * x;
        }
        ++n;
        const float d = f.depth_m.at<float>(v, u);
        if (d > 0.f) {
          dsum += d;
          dsq += double(d) * d;
          ++nd;
        }
      }
  }
  for (int k = 0; k < 3; ++k) {
    const double m = sum[k] / n;
    s.mean_rgb[k] = float(m);
    s.std_rgb[k] = float(std::max(1e-3, std::sqrt(std::max(0.0, sq[k] / n - m * m))));
  }
  if (nd > 0) {
    const double m = dsum / nd;
    s.depth_mean_m = float(m);
    s.depth_std_m = float(std::max(1e-3, std::sqrt(std::max(0.0, dsq / nd - m * m))));
  }
  return s;
}

std::vector<float> make_input_chw(const NetFrame& f, const NormStats& s) {
  std::vector<float> x(std::size_t(kInputChannels) * kNetWidth * kNetHeight);
  write_input_chw(f, s, x.data());
  return x;
}

void write_input_chw(const NetFrame& f, const NormStats& s, float* x) {
  if (f.color_bgr.rows != kNetHeight || f.color_bgr.cols != kNetWidth ||
      f.color_bgr.type() != CV_8UC3 || f.depth_m.rows != kNetHeight ||
      f.depth_m.cols != kNetWidth || f.depth_m.type() != CV_32FC1)
    throw InputError("make_input_chw: expected a 64x36 CV_8UC3 colour and CV_32FC1 depth frame");
  constexpr int plane = kNetWidth * kNetHeight;
  // (x / 255 - mean) / std as one multiply-add per channel.
  float scale[3], offset[3];
  for (int k = 0; k < 3; ++k) {
    scale[k] = 1.f / (255.f * s.std_rgb[k]);
    offset[k] = -s.mean_rgb[k] / s.std_rgb[k];
  }
  const float d_scale = 1.f / s.depth_std_m, d_offset = -s.depth_mean_m / s.depth_std_m;
  for (int v = 0; v < kNetHeight; ++v) {
    const cv::Vec3b* crow = f.color_bgr.ptr<cv::Vec3b>(v);
    const float* drow = f.depth_m.ptr<float>(v);
    for (int u = 0; u < kNetWidth; ++u) {
      const int i = v * kNetWidth + u;
      for (int k = 0; k < 3; ++k)  // channel k is R, G, B: OpenCV's index 2 - k
        x[k * plane + i] = float(crow[u][2 - k]) * scale[k] + offset[k];
      const bool valid = drow[u] > 0.f;
      x[3 * plane + i] = valid ? drow[u] * d_scale + d_offset : 0.f;
      x[4 * plane + i] = valid ? 1.f : 0.f;
    }
  }
}

}  // namespace clearbag::learn

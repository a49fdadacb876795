#include "clearbag/sim/realism.hpp"

#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

cv::Mat to_data_frame(const cv::Mat& full) {
  const cv::Rect roi(full.cols / 4, full.rows / 4, full.cols / 2, full.rows / 2);
  cv::Mat out;
  cv::resize(full(roi), out, cv::Size(64, 36), 0, 0, cv::INTER_LINEAR);
  return out;
}

FrameSetStats frame_set_stats(const std::vector<cv::Mat>& color, const std::vector<cv::Mat>& depth) {
  if (color.empty()) throw InputError("frame_set_stats: no colour frames");
  FrameSetStats s;
  s.frames = static_cast<int>(color.size());
  const int channels[] = {0, 1};
  const int bins[] = {30, 32};
  const float hr[] = {0, 180}, sr[] = {0, 256};
  const float* ranges[] = {hr, sr};
  double white = 0, edges = 0, pixels = 0, zeros = 0, dpix = 0;
  for (const auto& c : color) {
    if (c.type() != CV_8UC3) throw InputError("frame_set_stats: colour frames must be 8-bit BGR");
    cv::Mat hsv, grey, e;
    cv::cvtColor(c, hsv, cv::COLOR_BGR2HSV);
    cv::calcHist(&hsv, 1, channels, cv::Mat(), s.hsv_hist, 2, bins, ranges, true, !s.hsv_hist.empty());
    for (int v = 0; v < c.rows; ++v)
      for (int u = 0; u < c.cols; ++u) {
        const auto& p = c.at<cv::Vec3b>(v, u);
        white += std::min({p[0], p[1], p[2]}) >= 220;
      }
    cv::cvtColor(c, grey, cv::COLOR_BGR2GRAY);
    cv::Canny(grey, e, 100, 200);
    edges += cv::countNonZero(e);
    pixels += c.total();
  }
  for (const auto& d : depth) {
    zeros += static_cast<double>(d.total() - cv::countNonZero(d));
    dpix += d.total();
  }
  cv::normalize(s.hsv_hist, s.hsv_hist, 1.0, 0.0, cv::NORM_L1);
  s.white_fraction = white / pixels;
  s.edge_density = edges / pixels;
  s.depth_zero = dpix > 0 ? zeros / dpix : 0.0;
  return s;
}

double hsv_bhattacharyya(const FrameSetStats& a, const FrameSetStats& b) {
  return cv::compareHist(a.hsv_hist, b.hsv_hist, cv::HISTCMP_BHATTACHARYYA);
}

cv::Mat montage(const std::vector<cv::Mat>& sim, const std::vector<cv::Mat>& real, int per_row, int scale) {
  const int w = 64 * scale, h = 36 * scale;
  cv::Mat out(2 * h + 4, per_row * w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto place = [&](const std::vector<cv::Mat>& v, int row) {
    for (int i = 0; i < per_row && i < static_cast<int>(v.size()); ++i) {
      cv::Mat big;
      cv::resize(v[i], big, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
      big.copyTo(out(cv::Rect(i * w, row * (h + 4), w, h)));
    }
  };
  place(sim, 0);
  place(real, 1);
  return out;
}

}  // namespace clearbag::sim

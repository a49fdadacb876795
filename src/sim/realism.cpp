#include "clearbag/sim/realism.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

cv::Mat to_data_frame(const cv::Mat& full) {
  const cv::Rect roi(full.cols / 4, full.rows / 4, full.cols / 2, full.rows / 2);
  cv::Mat out;
  cv::resize(full(roi), out, cv::Size(64, 36), 0, 0, cv::INTER_LINEAR);
  return out;
}

FrameSetStats frame_set_stats(const std::vector<cv::Mat>& color,
                              const std::vector<cv::Mat>& depth) {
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
    cv::calcHist(&hsv, 1, channels, cv::Mat(), s.hsv_hist, 2, bins, ranges, true,
                 !s.hsv_hist.empty());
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

ColourRegion colour_region(const cv::Vec3b& hsv) {
  const int h = hsv[0], sat = hsv[1], val = hsv[2];
  if ((h < 22 || h > 172) && sat > 90 && val > 90) return ColourRegion::kBall;
  if (h >= 150 && sat > 110) return ColourRegion::kZip;
  if (h >= 60 && h <= 100 && sat > 80) return ColourRegion::kMat;
  return ColourRegion::kFilm;
}

const char* colour_region_name(ColourRegion r) {
  switch (r) {
    case ColourRegion::kMat:
      return "mat";
    case ColourRegion::kFilm:
      return "film";
    case ColourRegion::kBall:
      return "ball";
    case ColourRegion::kZip:
      return "zip";
  }
  return "?";
}

std::vector<RegionStats> region_stats(const std::vector<cv::Mat>& color) {
  if (color.empty()) throw InputError("region_stats: no colour frames");
  constexpr int kRegions = 4;
  std::vector<RegionStats> out(kRegions);
  std::vector<std::vector<int>> mins(kRegions);
  std::vector<double> count(kRegions, 0), edges(kRegions, 0), white(kRegions, 0);
  std::vector<cv::Mat> hists(kRegions);
  double pixels = 0, all_edges = 0;
  const int bins[] = {30, 32};
  const float hr[] = {0, 180}, sr[] = {0, 256};
  const float* ranges[] = {hr, sr};
  const int channels[] = {0, 1};
  for (const auto& c : color) {
    if (c.type() != CV_8UC3) throw InputError("region_stats: colour frames must be 8-bit BGR");
    cv::Mat hsv, grey, e;
    cv::cvtColor(c, hsv, cv::COLOR_BGR2HSV);
    cv::cvtColor(c, grey, cv::COLOR_BGR2GRAY);
    cv::Canny(grey, e, 100, 200);
    std::vector<cv::Mat> masks(kRegions);
    for (auto& m : masks) m = cv::Mat::zeros(c.size(), CV_8UC1);
    for (int v = 0; v < c.rows; ++v)
      for (int u = 0; u < c.cols; ++u) {
        const int r = static_cast<int>(colour_region(hsv.at<cv::Vec3b>(v, u)));
        const auto& p = c.at<cv::Vec3b>(v, u);
        const int mn = std::min({p[0], p[1], p[2]});
        masks[r].at<std::uint8_t>(v, u) = 255;
        count[r] += 1;
        mins[r].push_back(mn);
        white[r] += mn >= 220;
        for (int ch = 0; ch < 3; ++ch) out[r].mean_bgr[ch] += p[ch];
        if (e.at<std::uint8_t>(v, u)) {
          edges[r] += 1;
          all_edges += 1;
        }
      }
    for (int r = 0; r < kRegions; ++r)
      cv::calcHist(&hsv, 1, channels, masks[r], hists[r], 2, bins, ranges, true, !hists[r].empty());
    pixels += static_cast<double>(c.total());
  }
  auto pct = [](std::vector<int>& v, double q) {
    if (v.empty()) return 0.0;
    const std::size_t k =
        std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return static_cast<double>(v[k]);
  };
  for (int r = 0; r < kRegions; ++r) {
    RegionStats& s = out[r];
    s.share = count[r] / pixels;
    if (count[r] > 0) {
      s.mean_bgr /= count[r];
      s.white_fraction = white[r] / count[r];
      s.edge_density = edges[r] / count[r];
    }
    s.edge_share = all_edges > 0 ? edges[r] / all_edges : 0.0;
    s.min_p10 = pct(mins[r], 0.1);
    s.min_p50 = pct(mins[r], 0.5);
    s.min_p90 = pct(mins[r], 0.9);
    s.hsv_hist = hists[r];
    if (cv::sum(s.hsv_hist)[0] > 0) cv::normalize(s.hsv_hist, s.hsv_hist, 1.0, 0.0, cv::NORM_L1);
  }
  return out;
}

cv::Mat montage(const std::vector<cv::Mat>& sim, const std::vector<cv::Mat>& real, int per_row,
                int scale) {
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

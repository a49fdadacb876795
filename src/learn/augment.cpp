#include "clearbag/learn/augment.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace clearbag::learn {

namespace {
double mirror_angle_deg(double theta_deg) {
  // An undirected line mirrored in either image axis: θ -> -θ, kept in [0, 180).
  double t = std::fmod(180.0 - theta_deg, 180.0);
  if (t < 0) t += 180.0;
  return t;
}

LabelledFrame flipped(const LabelledFrame& in, int code) {
  LabelledFrame out;
  cv::flip(in.frame.color_bgr, out.frame.color_bgr, code);
  cv::flip(in.frame.depth_m, out.frame.depth_m, code);
  out.frame.map = in.frame.map;  // the augmented frame is synthetic; the map is kept for reference
  out.label = in.label;
  const int w = in.frame.color_bgr.cols, h = in.frame.color_bgr.rows;
  if (code == 1 || code == -1) out.label.u_px = (w - 1) - in.label.u_px;
  if (code == 0 || code == -1) out.label.v_px = (h - 1) - in.label.v_px;
  if (code != -1) out.label.theta_deg = mirror_angle_deg(in.label.theta_deg);
  return out;
}
}  // namespace

LabelledFrame flip_horizontal(const LabelledFrame& in) { return flipped(in, 1); }
LabelledFrame flip_vertical(const LabelledFrame& in) { return flipped(in, 0); }
LabelledFrame rotate_180(const LabelledFrame& in) { return flipped(in, -1); }

LabelledFrame shift(const LabelledFrame& in, int du, int dv) {
  LabelledFrame out = in;
  const int w = in.frame.color_bgr.cols, h = in.frame.color_bgr.rows;
  out.frame.color_bgr = cv::Mat(h, w, CV_8UC3);
  out.frame.depth_m = cv::Mat(h, w, CV_32FC1, cv::Scalar(0.f));
  for (int v = 0; v < h; ++v) {
    const int sv = v - dv;
    const int cv_ = std::clamp(sv, 0, h - 1);
    for (int u = 0; u < w; ++u) {
      const int su = u - du;
      out.frame.color_bgr.at<cv::Vec3b>(v, u) =
          in.frame.color_bgr.at<cv::Vec3b>(cv_, std::clamp(su, 0, w - 1));
      if (su >= 0 && su < w && sv >= 0 && sv < h)
        out.frame.depth_m.at<float>(v, u) = in.frame.depth_m.at<float>(sv, su);
    }
  }
  out.label.u_px = in.label.u_px + du;
  out.label.v_px = in.label.v_px + dv;
  return out;
}

LabelledFrame color_jitter(const LabelledFrame& in, double brightness, double contrast,
                           const std::array<double, 3>& gain_bgr) {
  LabelledFrame out = in;
  out.frame.color_bgr = in.frame.color_bgr.clone();
  for (int v = 0; v < out.frame.color_bgr.rows; ++v) {
    cv::Vec3b* row = out.frame.color_bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < out.frame.color_bgr.cols; ++u)
      for (int k = 0; k < 3; ++k) {
        const double c =
            ((row[u][k] - 128.0) * contrast + 128.0 + 255.0 * brightness) * gain_bgr[k];
        row[u][k] = cv::saturate_cast<std::uint8_t>(c);
      }
  }
  return out;
}

LabelledFrame depth_dropout(const LabelledFrame& in, double fraction, std::mt19937& rng) {
  LabelledFrame out = in;
  out.frame.depth_m = in.frame.depth_m.clone();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int v = 0; v < out.frame.depth_m.rows; ++v) {
    float* row = out.frame.depth_m.ptr<float>(v);
    for (int u = 0; u < out.frame.depth_m.cols; ++u)
      if (row[u] > 0.f && u01(rng) < fraction) row[u] = 0.f;
  }
  return out;
}

LabelledFrame random_augment(const LabelledFrame& in, std::mt19937& rng, int max_shift_px,
                             bool flips) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> shift_px(-max_shift_px, max_shift_px);
  // Draw every parameter first, in a fixed order, so the sequence does not depend on the image.
  const bool fh = u01(rng) < 0.5 && flips, fv = u01(rng) < 0.5 && flips;
  const int du = shift_px(rng), dv = shift_px(rng);
  const double brightness = -0.1 + 0.2 * u01(rng);
  const double contrast = 0.8 + 0.4 * u01(rng);
  std::array<double, 3> gain{};
  for (double& g : gain) g = 0.92 + 0.16 * u01(rng);
  const double dropout = 0.3 * u01(rng);

  LabelledFrame f = in;
  if (fh && fv)
    f = rotate_180(f);
  else if (fh)
    f = flip_horizontal(f);
  else if (fv)
    f = flip_vertical(f);
  if (du != 0 || dv != 0) f = shift(f, du, dv);
  f = color_jitter(f, brightness, contrast, gain);
  return depth_dropout(f, dropout, rng);
}

}  // namespace clearbag::learn

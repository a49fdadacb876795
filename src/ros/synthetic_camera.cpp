#include "clearbag/ros/synthetic_camera.hpp"

#include <opencv2/imgproc.hpp>

#include <random>

#include "clearbag/core/errors.hpp"

namespace clearbag::ros {

SyntheticCamera::SyntheticCamera(SyntheticCameraConfig config) : config_(config) {
  if (config_.width_px < 16 || config_.height_px < 16)
    throw ConfigError("SyntheticCameraConfig.width_px/height_px: expected >= 16 px");
  if (!(config_.rate_hz > 0)) throw ConfigError("SyntheticCameraConfig.rate_hz: expected > 0 Hz");
  const int w = config_.width_px, h = config_.height_px;
  // The paper's scale (2200 px/m at the table) for a 1280-wide image; proportional otherwise.
  const double f = 2200.0 * config_.table_depth_m * w / 1280.0;
  K_ = PinholeIntrinsics{f, f, 0.5 * (w - 1), 0.5 * (h - 1), w, h};
  std::mt19937 rng(static_cast<unsigned>(config_.seed));
  std::uniform_real_distribution<double> u(0.3, 0.7), a(0.0, CV_PI);
  color_ = cv::Mat(h, w, CV_8UC3, cv::Scalar(60, 90, 120));  // brown-ish table (BGR)
  depth_m_ = cv::Mat(h, w, CV_32FC1, cv::Scalar(static_cast<float>(config_.table_depth_m)));
  const cv::Point centre(static_cast<int>(u(rng) * w), static_cast<int>(u(rng) * h));
  const cv::Size axes(static_cast<int>(0.12 * w), static_cast<int>(0.08 * w));
  const double angle_deg = a(rng) * 180.0 / CV_PI;
  cv::Mat blob = color_.clone();
  cv::ellipse(blob, centre, axes, angle_deg, 0, 360, cv::Scalar(200, 200, 200), cv::FILLED, cv::LINE_AA);
  cv::addWeighted(blob, 0.35, color_, 0.65, 0.0, color_);  // translucent film
  cv::ellipse(color_, centre, axes, angle_deg, 0, 360, cv::Scalar(235, 235, 235), 2, cv::LINE_AA);
  cv::ellipse(color_, centre, cv::Size(axes.width / 2, axes.height / 6), angle_deg, 0, 360,
              cv::Scalar(250, 250, 250), 2, cv::LINE_AA);  // a crease highlight
  cv::ellipse(depth_m_, centre, axes, angle_deg, 0, 360,
              cv::Scalar(static_cast<float>(config_.table_depth_m - 0.03)), cv::FILLED);
}

RgbdFrame SyntheticCamera::frame_at(double stamp_s) const {
  RgbdFrame f;
  f.color_bgr = color_;
  f.depth_m = depth_m_;
  f.stamp_s = stamp_s;
  f.intrinsics = K_;
  return f;
}

std::optional<RgbdFrame> SyntheticCamera::next_frame() {
  RgbdFrame f = frame_at(config_.start_stamp_s + static_cast<double>(index_++) / config_.rate_hz);
  f.color_bgr = f.color_bgr.clone();
  f.depth_m = f.depth_m.clone();
  return f;
}

}  // namespace clearbag::ros

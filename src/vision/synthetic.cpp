#include "clearbag/vision/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision {

SyntheticScene SyntheticScene::scaled(double factor) const {
  SyntheticScene s = *this;
  s.width_px = static_cast<int>(std::lround(width_px * factor));
  s.height_px = static_cast<int>(std::lround(height_px * factor));
  s.ball_centre_px *= factor;
  s.ball_radius_px *= factor;
  for (auto& c : s.creases) {
    c.centre_px *= factor;
    c.length_px *= factor;
    c.width_px *= factor;
  }
  return s;
}

namespace {
cv::Point2d to_cv(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

// Crease end points: direction (cos, -sin) in (u, v).
std::pair<cv::Point, cv::Point> crease_ends(const SyntheticCrease& c) {
  const Eigen::Vector2d d(std::cos(c.theta_image_rad), -std::sin(c.theta_image_rad));
  const Eigen::Vector2d a = c.centre_px - 0.5 * c.length_px * d,
                        b = c.centre_px + 0.5 * c.length_px * d;
  return {cv::Point(static_cast<int>(std::lround(a.x())), static_cast<int>(std::lround(a.y()))),
          cv::Point(static_cast<int>(std::lround(b.x())), static_cast<int>(std::lround(b.y())))};
}

// Draws at the given (full) size.
RgbdFrame draw_full(const SyntheticScene& s) {
  const int W = s.width_px, H = s.height_px;
  const double px_per_m = 2200.0 * W / 1280.0;             // the paper's 22 px/cm at 1280 wide
  cv::Mat color(H, W, CV_8UC3, cv::Scalar(115, 125, 35));  // teal mat (BGR)
  cv::Mat depth(H, W, CV_32FC1, cv::Scalar(static_cast<float>(s.table_depth_m)));

  // Film: a soft-edged translucent patch over ball and creases (no sharp outline for Canny).
  cv::Mat film(H, W, CV_32FC1, cv::Scalar(0.f));
  if (s.draw_film) {
    std::vector<cv::Point> pts;
    auto add = [&](const Eigen::Vector2d& p) { pts.emplace_back(int(p.x()), int(p.y())); };
    if (s.draw_ball) add(s.ball_centre_px);
    for (const auto& c : s.creases) {
      const auto [a, b] = crease_ends(c);
      pts.push_back(a);
      pts.push_back(b);
    }
    if (!pts.empty()) {
      const cv::Rect box = cv::boundingRect(pts);
      const double margin = 0.08 * W;
      // Drawn and blurred at 1/8 size (a wide blur is costly), then enlarged: it is smooth anyway.
      const double q = 0.125;
      cv::Mat small(std::max(1, int(H * q)), std::max(1, int(W * q)), CV_32FC1, cv::Scalar(0.f));
      cv::ellipse(small,
                  cv::Point(int((box.x + box.width / 2) * q), int((box.y + box.height / 2) * q)),
                  cv::Size(int((box.width / 2 + margin) * q), int((box.height / 2 + margin) * q)),
                  0, 0, 360, cv::Scalar(1.f), cv::FILLED);
      cv::GaussianBlur(small, small, cv::Size(0, 0), 0.04 * W * q);
      cv::resize(small, film, film.size(), 0, 0, cv::INTER_LINEAR);
      for (int r = 0; r < H; ++r) {
        const float* m = film.ptr<float>(r);
        cv::Vec3b* px = color.ptr<cv::Vec3b>(r);
        for (int c = 0; c < W; ++c) {
          const float a = 0.45f * m[c];
          for (int k = 0; k < 3; ++k)
            px[c][k] = cv::saturate_cast<uchar>((1.f - a) * px[c][k] + a * 200.f);
        }
      }
    }
  }

  // Creases: bright lines; the film around each is raised (a soft ridge in the depth).
  for (const auto& c : s.creases) {
    const auto [a, b] = crease_ends(c);
    cv::line(color, a, b, cv::Scalar(235, 235, 235), std::max(1, int(std::lround(c.width_px))),
             cv::LINE_AA);
    if (c.height_m > 0.0) {
      // A soft ridge, drawn and blurred at 1/4 size and enlarged.
      const double q = 0.25;
      cv::Mat ridge(std::max(1, int(H * q)), std::max(1, int(W * q)), CV_32FC1, cv::Scalar(0.f));
      cv::line(ridge, cv::Point(int(a.x * q), int(a.y * q)), cv::Point(int(b.x * q), int(b.y * q)),
               cv::Scalar(1.f), std::max(1, int(std::lround(4 * c.width_px * q))));
      cv::GaussianBlur(ridge, ridge, cv::Size(0, 0), std::max(0.5, 2.0 * c.width_px * q));
      cv::Mat full;
      cv::resize(ridge, full, depth.size(), 0, 0, cv::INTER_LINEAR);
      depth -= full * c.height_m;
    }
  }

  // Ball: an orange disc with a highlight; opaque, so the depth sees its top.
  if (s.draw_ball) {
    const cv::Point2d bc = to_cv(s.ball_centre_px);
    const double r = s.ball_radius_px;
    cv::circle(color, cv::Point(int(std::lround(bc.x)), int(std::lround(bc.y))),
               int(std::lround(r)), cv::Scalar(20, 110, 250), cv::FILLED, cv::LINE_AA);
    cv::circle(color, cv::Point(int(std::lround(bc.x - 0.3 * r)), int(std::lround(bc.y - 0.3 * r))),
               std::max(1, int(std::lround(0.3 * r))), cv::Scalar(120, 200, 255), cv::FILLED,
               cv::LINE_AA);
    const double r_m = r / px_per_m;
    for (int v = std::max(0, int(bc.y - r)); v <= std::min(H - 1, int(bc.y + r)); ++v) {
      for (int u = std::max(0, int(bc.x - r)); u <= std::min(W - 1, int(bc.x + r)); ++u) {
        const double d_m = std::hypot(u - bc.x, v - bc.y) / px_per_m;
        if (d_m < r_m)
          depth.at<float>(v, u) = float(s.table_depth_m - r_m - std::sqrt(r_m * r_m - d_m * d_m));
      }
    }
  }

  cv::RNG rng(s.seed);
  if (s.noise_grey_levels > 0.0) {
    cv::Mat noise(H, W, CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, s.noise_grey_levels);
    cv::Mat c16;
    color.convertTo(c16, CV_16SC3);
    c16 += noise;
    c16.convertTo(color, CV_8UC3);
  }
  // Clear film gives no depth reading on most of its pixels (the ball is opaque and seen).
  cv::Mat u01(H, W, CV_32FC1);
  rng.fill(u01, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat drop = (film > 0.5f) & (u01 < static_cast<float>(s.missing_depth_fraction));
  if (s.draw_ball)
    cv::circle(
        drop,
        cv::Point(int(std::lround(s.ball_centre_px.x())), int(std::lround(s.ball_centre_px.y()))),
        int(std::lround(s.ball_radius_px)), cv::Scalar(0), cv::FILLED);
  depth.setTo(0.f, drop);
  RgbdFrame f;
  f.color_bgr = color;
  f.depth_m = cv::max(depth, 0.f);
  return f;
}
}  // namespace

RgbdFrame draw_synthetic_frame(const SyntheticScene& scene) {
  if (scene.width_px < 8 || scene.height_px < 8)
    throw InputError("SyntheticScene: image must be at least 8x8 px, got " +
                     std::to_string(scene.width_px) + "x" + std::to_string(scene.height_px));
  // Small frames are drawn large and reduced by area averaging, as the paper made its 64x36 frames.
  const int k = std::max(1, static_cast<int>(std::ceil(640.0 / scene.width_px)));
  if (k == 1) return draw_full(scene);
  RgbdFrame big = draw_full(scene.scaled(k));
  RgbdFrame f;
  cv::resize(big.color_bgr, f.color_bgr, cv::Size(scene.width_px, scene.height_px), 0, 0,
             cv::INTER_AREA);
  cv::resize(big.depth_m, f.depth_m, cv::Size(scene.width_px, scene.height_px), 0, 0,
             cv::INTER_NEAREST);
  return f;
}

}  // namespace clearbag::vision

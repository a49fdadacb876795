#include "clearbag/vision/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision {

cv::Mat draw_overlay(const cv::Mat& color_bgr, const ClassicalDetection& d) {
  if (color_bgr.empty() || color_bgr.type() != CV_8UC3)
    throw InputError("draw_overlay: expected a non-empty 8-bit BGR image");
  // Enlarge small frames by an integer factor so that the marks stay legible.
  const int m = std::max(1, static_cast<int>(std::ceil(640.0 / color_bgr.cols)));
  cv::Mat out;
  if (m > 1)
    cv::resize(color_bgr, out, cv::Size(), m, m, cv::INTER_NEAREST);
  else
    out = color_bgr.clone();
  // Pixel centres: u_out = (u + 0.5) * m - 0.5.
  auto map = [m](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() + 0.5) * m - 0.5)),
                     static_cast<int>(std::lround((p.y() + 0.5) * m - 0.5)));
  };
  const int t = std::max(1, static_cast<int>(std::lround(out.cols / 640.0)));

  const cv::Scalar green(0, 255, 0), red(0, 0, 255), cyan(255, 255, 0), ball_colour(255, 0, 255),
      grey(160, 160, 160);
  std::vector<std::vector<cv::Point>> contours;
  contours.reserve(d.contours.size());
  for (const auto& c : d.contours) {
    std::vector<cv::Point> mc;
    mc.reserve(c.size());
    for (const auto& p : c) mc.push_back(map(Eigen::Vector2d(p.x, p.y)));
    contours.push_back(std::move(mc));
  }
  cv::drawContours(out, contours, -1, green, t);
  for (std::size_t i = 1; i < d.ranking.size(); ++i)
    cv::circle(out, map(d.ranking[i].stats.centroid_px), 2 * t, green, cv::FILLED);

  if (d.ball)
    cv::circle(out, map(d.ball->centre_px), static_cast<int>(std::lround(d.ball->radius_px * m)),
               ball_colour, t, cv::LINE_AA);
  if (d.rejected_ball)
    cv::circle(out, map(d.rejected_ball->centre_px),
               std::max(1, static_cast<int>(std::lround(d.rejected_ball->radius_px * m))), grey, t,
               cv::LINE_AA);

  if (!d.ranking.empty()) {
    const auto& best = d.ranking.front().stats;
    const double half = 1.5 * (d.ball ? d.ball->radius_px : 20.0 * d.px_scale);
    const Eigen::Vector2d dir(std::cos(best.theta_image_rad), -std::sin(best.theta_image_rad));
    cv::line(out, map(best.centroid_px - half * dir), map(best.centroid_px + half * dir), cyan, 2 * t,
             cv::LINE_AA);
    cv::circle(out, map(best.centroid_px), 4 * t, red, cv::FILLED, cv::LINE_AA);
  }
  if (!d.no_grasp_reason.empty())
    cv::putText(out, "no grasp: " + d.no_grasp_reason, cv::Point(8 * t, 24 * t),
                cv::FONT_HERSHEY_SIMPLEX, 0.7 * t, red, t, cv::LINE_AA);
  return out;
}

}  // namespace clearbag::vision

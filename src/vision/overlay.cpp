#include "clearbag/vision/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision {

namespace {
const cv::Scalar kGreen(0, 255, 0), kRed(0, 0, 255), kCyan(255, 255, 0), kBall(255, 0, 255),
    kGrey(160, 160, 160);

// A copy enlarged by an integer factor m (at least 640 px wide) and the pixel mapping into it.
struct Canvas {
  cv::Mat image;
  int m = 1;                                       // enlargement
  int thickness = 1;                               // line thickness [px of the canvas]
  cv::Point map(const Eigen::Vector2d& p) const {  // pixel centres: u' = (u + 0.5) m - 0.5
    return {static_cast<int>(std::lround((p.x() + 0.5) * m - 0.5)),
            static_cast<int>(std::lround((p.y() + 0.5) * m - 0.5))};
  }
};

Canvas make_canvas(const cv::Mat& color_bgr) {
  if (color_bgr.empty() || color_bgr.type() != CV_8UC3)
    throw InputError("overlay: expected a non-empty 8-bit BGR image");
  Canvas c;
  c.m = std::max(1, static_cast<int>(std::ceil(640.0 / color_bgr.cols)));
  if (c.m > 1)
    cv::resize(color_bgr, c.image, cv::Size(), c.m, c.m, cv::INTER_NEAREST);
  else
    c.image = color_bgr.clone();
  c.thickness = std::max(1, static_cast<int>(std::lround(c.image.cols / 640.0)));
  return c;
}

void draw_target(Canvas& c, const Eigen::Vector2d& uv, double theta, double half_length_px) {
  const Eigen::Vector2d dir(std::cos(theta), -std::sin(theta));
  cv::line(c.image, c.map(uv - half_length_px * dir), c.map(uv + half_length_px * dir), kCyan,
           2 * c.thickness, cv::LINE_AA);
  cv::circle(c.image, c.map(uv), 4 * c.thickness, kRed, cv::FILLED, cv::LINE_AA);
}

void draw_reason(Canvas& c, const std::string& reason) {
  if (reason.empty()) return;
  const int t = c.thickness;
  cv::putText(c.image, "no grasp: " + reason, cv::Point(8 * t, 24 * t), cv::FONT_HERSHEY_SIMPLEX,
              0.7 * t, kRed, t, cv::LINE_AA);
}
}  // namespace

cv::Mat draw_overlay(const cv::Mat& color_bgr, const ClassicalDetection& d) {
  Canvas c = make_canvas(color_bgr);
  std::vector<std::vector<cv::Point>> contours;
  contours.reserve(d.contours.size());
  for (const auto& contour : d.contours) {
    std::vector<cv::Point> mc;
    mc.reserve(contour.size());
    for (const auto& p : contour) mc.push_back(c.map(Eigen::Vector2d(p.x, p.y)));
    contours.push_back(std::move(mc));
  }
  cv::drawContours(c.image, contours, -1, kGreen, c.thickness);
  for (std::size_t i = 1; i < d.ranking.size(); ++i)
    cv::circle(c.image, c.map(d.ranking[i].stats.centroid_px), 2 * c.thickness, kGreen, cv::FILLED);
  if (d.ball)
    cv::circle(c.image, c.map(d.ball->centre_px),
               static_cast<int>(std::lround(d.ball->radius_px * c.m)), kBall, c.thickness,
               cv::LINE_AA);
  if (d.rejected_ball)
    cv::circle(c.image, c.map(d.rejected_ball->centre_px),
               std::max(1, static_cast<int>(std::lround(d.rejected_ball->radius_px * c.m))), kGrey,
               c.thickness, cv::LINE_AA);
  if (!d.ranking.empty()) {
    const auto& best = d.ranking.front().stats;
    const double half = 1.5 * (d.ball ? d.ball->radius_px : 20.0 * d.px_scale);
    draw_target(c, best.centroid_px, best.theta_image_rad, half);
  }
  draw_reason(c, d.no_grasp_reason);
  return c.image;
}

cv::Mat draw_proposals_overlay(const cv::Mat& color_bgr, const PlanResult& result,
                               double length_px) {
  Canvas c = make_canvas(color_bgr);
  for (std::size_t i = 1; i < result.proposals.size(); ++i)
    cv::circle(c.image, c.map(result.proposals[i].uv_px), 2 * c.thickness, kRed, cv::FILLED);
  if (result.found())
    draw_target(c, result.best().uv_px, result.best().theta_image_rad, 0.5 * length_px);
  draw_reason(c, result.no_grasp_reason);
  return c.image;
}

}  // namespace clearbag::vision

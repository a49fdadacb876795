#include "clearbag/vision/contour_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"

namespace clearbag::vision {

std::optional<double> principal_axis_angle(const std::vector<cv::Point>& points,
                                           double* axis_ratio) {
  if (points.size() < 2) return std::nullopt;
  // Mean and scatter in double; points are small integers so this is exact enough.
  double mu = 0.0, mv = 0.0;
  for (const cv::Point& p : points) {
    mu += p.x;
    mv += p.y;
  }
  const double n = static_cast<double>(points.size());
  mu /= n;
  mv /= n;
  double suu = 0.0, svv = 0.0, suv = 0.0;
  for (const cv::Point& p : points) {
    const double du = p.x - mu, dv = p.y - mv;
    suu += du * du;
    svv += dv * dv;
    suv += du * dv;
  }
  const double half_trace = 0.5 * (suu + svv);
  const double root = std::hypot(0.5 * (suu - svv), suv);
  const double major = half_trace + root, minor = std::max(0.0, half_trace - root);
  if (!(major > 0.0) || !std::isfinite(major)) return std::nullopt;  // all points coincide
  if (axis_ratio) *axis_ratio = std::sqrt(minor / major);
  // Major axis at angle a in (u, v) (v down): tan(2a) = 2 suv / (suu - svv). On screen (v up) the
  // same direction is at -a, counter-clockwise.
  const double a = 0.5 * std::atan2(2.0 * suv, suu - svv);
  return wrap_half_turn(-a);
}

std::optional<ContourStats> contour_stats(const std::vector<cv::Point>& contour,
                                          double min_area_px2) {
  if (contour.size() < 3) return std::nullopt;
  const cv::Moments m = cv::moments(contour);
  const double area = std::abs(m.m00);
  if (!(area > min_area_px2)) return std::nullopt;  // the original divided by this
  ContourStats s;
  s.area_px2 = area;
  s.centroid_px = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  s.perimeter_px = cv::arcLength(contour, /*closed=*/true);
  const auto theta = principal_axis_angle(contour, &s.axis_ratio);
  if (!theta) return std::nullopt;
  s.theta_image_rad = *theta;
  if (!s.centroid_px.allFinite() || !std::isfinite(s.perimeter_px)) return std::nullopt;
  return s;
}

std::vector<RankedContour> rank_by_ball_clearance(
    const std::vector<std::optional<ContourStats>>& stats, const Ball& ball,
    double min_perimeter_px, double clearance_factor) {
  std::vector<RankedContour> out;
  const double r = std::max(ball.radius_px, 1e-9);
  for (std::size_t i = 0; i < stats.size(); ++i) {
    if (!stats[i] || !(stats[i]->perimeter_px > min_perimeter_px)) continue;
    const double clearance =
        (stats[i]->centroid_px - ball.centre_px).norm() - clearance_factor * ball.radius_px;
    if (!(clearance > 0.0)) continue;
    RankedContour rc;
    rc.contour_index = static_cast<int>(i);
    rc.stats = *stats[i];
    rc.clearance_px = clearance;
    rc.cost = clearance / r;
    out.push_back(rc);
  }
  std::stable_sort(out.begin(), out.end(), [](const RankedContour& a, const RankedContour& b) {
    return a.clearance_px < b.clearance_px;
  });
  return out;
}

std::optional<Ball> largest_blob_circle(const cv::Mat& mask_u8,
                                        std::vector<std::vector<cv::Point>>& contours) {
  contours.clear();
  cv::findContours(mask_u8, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (contours.empty()) return std::nullopt;
  std::size_t best = 0;
  double best_area = -1.0;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {  // first of equals, as Python's max()
      best_area = a;
      best = i;
    }
  }
  cv::Point2f c;
  float radius = 0.f;
  cv::minEnclosingCircle(contours[best], c, radius);
  Ball b;
  b.centre_px = Eigen::Vector2d(c.x, c.y);
  b.radius_px = radius;
  return b;
}

}  // namespace clearbag::vision

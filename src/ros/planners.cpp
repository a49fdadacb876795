#include "clearbag/ros/planners.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::ros {

PlanResult ImageCentrePlanner::plan(const RgbdFrame& frame) {
  validate_frame(frame, "image_centre planner input");
  GraspProposal p;
  p.uv_px = {0.5 * (frame.width() - 1), 0.5 * (frame.height() - 1)};
  p.theta_image_rad = 0.0;
  p.score = 0.0;
  p.stamp_s = frame.stamp_s;
  PlanResult r;
  r.proposals.push_back(p);
  map_proposals_to_world(frame, r.proposals);
  return r;
}

std::vector<std::string> planner_names() { return {"image_centre"}; }

std::unique_ptr<GraspPlanner> make_planner(const std::string& name) {
  if (name == "image_centre") return std::make_unique<ImageCentrePlanner>();
  std::string known;
  for (const auto& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("planner = '" + name + "': unknown planner (known: " + known + ")");
}

cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption) {
  cv::Mat out = frame.color_bgr.clone();
  const double half_length_px = 0.04 * std::max(out.cols, out.rows);
  for (std::size_t i = result.proposals.size(); i-- > 0;) {
    const GraspProposal& p = result.proposals[i];
    const cv::Scalar colour = i == 0 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 220, 255);
    const cv::Point2d c(p.uv_px.x(), p.uv_px.y());
    const cv::Point2d d(std::cos(p.theta_image_rad), -std::sin(p.theta_image_rad));
    cv::line(out, c - half_length_px * d, c + half_length_px * d, colour, 2, cv::LINE_AA);
    cv::circle(out, c, 5, colour, cv::FILLED, cv::LINE_AA);
  }
  const std::string text = result.found() ? caption : caption + " | no grasp: " + result.no_grasp_reason;
  cv::putText(out, text, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  return out;
}

}  // namespace clearbag::ros

#include "clearbag/ros/planners.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "clearbag/core/errors.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/vision/overlay.hpp"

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

std::vector<std::string> planner_names() {
  std::vector<std::string> names;
  for (const auto& [name, description] : planners::planner_names()) names.push_back(name);
  names.push_back("image_centre");
  return names;
}

std::unique_ptr<GraspPlanner> make_planner(const std::string& name, const std::string& config_path,
                                           const std::string& model_path) {
  if (name == "image_centre") {
    if (!config_path.empty() || !model_path.empty())
      throw ConfigError("planner = 'image_centre' takes no planner_config or planner_model");
    return std::make_unique<ImageCentrePlanner>();
  }
  for (const auto& n : planner_names())
    if (n == name) return planners::make_planner({name, model_path, config_path});
  std::string known;
  for (const auto& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("planner = '" + name + "': unknown planner (known: " + known + ")");
}

cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption) {
  cv::Mat out = vision::draw_proposals_overlay(frame.color_bgr, result, 0.08 * std::max(frame.width(), frame.height()));
  const std::string text = result.found() ? caption : caption + " | no grasp: " + result.no_grasp_reason;
  cv::putText(out, text, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  return out;
}

}  // namespace clearbag::ros

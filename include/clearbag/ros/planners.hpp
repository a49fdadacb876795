#pragma once
/// The planners the vision node can run, by name, and the debug overlay it publishes.

#include <memory>
#include <string>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::ros {

/// A plumbing planner for the ROS graph, not a grasp planner: it proposes the image centre at
/// image angle 0 with score 0 on every valid frame. It lets node rates, latencies and frame
/// handling be measured independently of any vision algorithm (name "image_centre").
class ImageCentrePlanner final : public GraspPlanner {
 public:
  PlanResult plan(const RgbdFrame& frame) override;
  std::string name() const override { return "image_centre"; }
};

/// Names make_planner() accepts.
std::vector<std::string> planner_names();

/// The planner called `name`. Throws ConfigError naming the known planners for an unknown name.
std::unique_ptr<GraspPlanner> make_planner(const std::string& name);

/// The colour image with the proposals drawn on it (best in green, others in yellow: a dot at the
/// pixel and the grasp line through it) and a one-line caption. Returns a new CV_8UC3 image.
cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption);

}  // namespace clearbag::ros

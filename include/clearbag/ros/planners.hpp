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

/// Names make_planner() accepts: every planner of clearbag (planners::planner_names(): classical,
/// classical-exact, classical-depth, border, and learned when module learn is built) and
/// image_centre.
std::vector<std::string> planner_names();

/// The planner called `name`, as `clearbag detect --planner NAME [--config FILE] [--model FILE]`,
/// so the vision node runs exactly what the CLI and the simulated trials run. config_path: a JSON
/// file of the classical or border planner's config; model_path: the learned planner's model file
/// (empty = defaults). Throws ConfigError naming the known planners for an unknown name,
/// InputError for a bad config or model file.
std::unique_ptr<GraspPlanner> make_planner(const std::string& name, const std::string& config_path = "",
                                           const std::string& model_path = "");

/// The colour image with the proposals drawn on it (vision::draw_proposals_overlay) and a one-line
/// caption (planner, timing, drop counters, or the no-grasp reason). Returns a new CV_8UC3 image.
cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption);

}  // namespace clearbag::ros

#pragma once
/// The debug overlay the vision node publishes: what the planner proposed on the frame it planned.

#include <opencv2/core.hpp>
#include <string>

#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::ros {

/// The colour image with the proposals drawn on it (vision::draw_proposals_overlay) and a one-line
/// caption (planner, timing, drop counters, or the no-grasp reason). Returns a new CV_8UC3 image.
cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption);

}  // namespace clearbag::ros

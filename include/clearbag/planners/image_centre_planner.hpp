#pragma once
/// A plumbing planner, not a grasp planner: it lets node rates, latencies and frame handling be
/// measured independently of any vision algorithm.

#include <string>

#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::planners {

/// Proposes the image centre at image angle 0 with score 0 on every valid frame (name
/// "image_centre"), mapped into W through the frame's camera model as every planner's proposals.
class ImageCentrePlanner final : public GraspPlanner {
 public:
  PlanResult plan(const RgbdFrame& frame) override;
  std::string name() const override { return "image_centre"; }
};

}  // namespace clearbag::planners

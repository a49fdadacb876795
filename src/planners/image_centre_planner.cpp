#include "clearbag/planners/image_centre_planner.hpp"

namespace clearbag::planners {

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

}  // namespace clearbag::planners

#pragma once
/// The grasp planner interface: a frame in, ranked grasp proposals out.

#include <string>
#include <vector>

#include "clearbag/core/grasp.hpp"
#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag {

/// What a planner found in one frame. "No grasp" is a normal outcome, not an error.
struct PlanResult {
  std::vector<GraspProposal> proposals;  ///< ranked, best first; empty when no grasp was found
  std::string no_grasp_reason;           ///< why nothing was found (e.g. "no_ball"), when empty

  bool found() const { return !proposals.empty(); }
  const GraspProposal& best() const { return proposals.front(); }

  static PlanResult none(std::string reason) {
    PlanResult r;
    r.no_grasp_reason = std::move(reason);
    return r;
  }
};

/// A grasp planner: one RGB-D frame in, ranked grasp proposals (or "no grasp") out.
class GraspPlanner {
 public:
  virtual ~GraspPlanner() = default;
  /// Plans on one frame. Proposals carry pixels of this frame and, when the frame has a camera
  /// model, their pose in W. Throws InputError only for frames that fail validate_frame().
  virtual PlanResult plan(const RgbdFrame& frame) = 0;
  /// The planner's name as used on the command line ("classical", "learned", ...).
  virtual std::string name() const = 0;
};

/// Fills proposal.pose for every proposal from the frame's camera model (no-op without one).
/// Depth at the pixel is used when the frame has a valid reading there.
void map_proposals_to_world(const RgbdFrame& frame, std::vector<GraspProposal>& proposals);

}  // namespace clearbag

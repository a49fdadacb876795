// The outcome of a grasp by ground truth (the simulator's judgement, not the robot's).
#include "clearbag/sim/grasp_outcome.hpp"

namespace clearbag::sim {

std::string to_string(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::kSuccess:
      return "success";
    case GraspOutcome::kSlippedClosing:
      return "slipped_closing";
    case GraspOutcome::kSlippedLifting:
      return "slipped_lifting";
    case GraspOutcome::kBallOnly:
      return "ball_only";
    case GraspOutcome::kUnstable:
      return "unstable";
  }
  return "?";
}

GraspOutcome classify_outcome(const HeldState& s) {
  if (s.unstable) return GraspOutcome::kUnstable;
  if (s.bag_lifted && (s.film_caught || s.ball_up)) return GraspOutcome::kSuccess;
  if (s.ball_up) return GraspOutcome::kBallOnly;
  if (s.n_caught > 0) return GraspOutcome::kSlippedLifting;
  return GraspOutcome::kSlippedClosing;
}

HeldState held_state(const World& w, double lift_height_m) {
  const auto& c = w.capture();
  HeldState s;
  s.unstable = w.status().unstable;
  s.film_caught = c.captured && !c.anchors.empty();
  s.bag_lifted = w.film_heights(lift_height_m).fraction_above_lift > 0.5;
  s.ball_up =
      w.ball_between_pads() && w.ball_position_W().z() - w.config().table_z_m > lift_height_m;
  s.n_caught = c.n_caught;
  return s;
}

GraspOutcome classify_outcome(const World& w, double lift_height_m) {
  return classify_outcome(held_state(w, lift_height_m));
}

}  // namespace clearbag::sim

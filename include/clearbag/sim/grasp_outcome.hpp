#pragma once
/// The outcome of a grasp by ground truth after the hold: what the simulator sees, used to score
/// pinches and trials (the robot's own view of its outcome is the executor's).

#include <string>

#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

/// Outcome of a grasp, by ground truth after the hold. The paper's task is to pick up the bag
/// with the ping-pong ball inside it; a grasp succeeds when the bag comes up and stays up, held
/// by film caught between the pads or by the ball pinched through the film.
enum class GraspOutcome {
  kSuccess,         ///< most of the film lifted and held, by caught film or by the ball in the pads
  kSlippedClosing,  ///< the fingers closed without catching film (or caught nothing but air)
  kSlippedLifting,  ///< film was caught at closure but slid out during the lift or hold
  kBallOnly,        ///< the pads hold the ball (through the film) up, but the bag is not lifted
  kUnstable,        ///< the physics went unstable (see World::status())
};
std::string to_string(GraspOutcome o);

/// What ground truth shows at the end of a hold: the inputs of classify_outcome.
struct HeldState {
  bool unstable = false;     ///< the physics went unstable
  bool film_caught = false;  ///< the capture model holds film between the pads (anchors active)
  bool bag_lifted = false;   ///< more than half of the film particles above the lift height
  bool ball_up = false;      ///< the ball between the pads and above the lift height
  int n_caught = 0;          ///< film particles caught during the grasp, slipped ones included
};

/// The outcome of a held state: unstable; else success when the bag is lifted and held by film
/// or by the ball; else ball_only when the ball is up; else slipped while lifting when film was
/// caught at some point; else slipped while closing.
GraspOutcome classify_outcome(const HeldState& state);

/// The held state of `world` now, with film counted as lifted above `lift_height_m` [m] over the
/// table, and its outcome.
HeldState held_state(const World& world, double lift_height_m);
GraspOutcome classify_outcome(const World& world, double lift_height_m);

}  // namespace clearbag::sim

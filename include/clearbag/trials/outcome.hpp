#pragma once
/// What one grasp trial was and how it ended: the record written per trial to trials.jsonl.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>

#include "clearbag/core/grasp.hpp"

namespace clearbag::trials {

/// Fingertip material.
enum class Tips { kRubber, kTape };
/// Bag state.
enum class Bag { kFlat, kCrumpled };
/// Simulation fidelity (docs/trials.md).
enum class Fidelity { kPinch, kFull };
/// "rubber", "tape"; "flat", "crumpled"; "pinch", "full": the names on the command line and in
/// records.
const char* to_string(Tips tips);
const char* to_string(Bag bag);
const char* to_string(Fidelity fidelity);
/// Parse a name; throw ConfigError naming `what` (the flag or field) and the bad value.
Tips parse_tips(const std::string& s, const std::string& what = "tips");
Bag parse_bag(const std::string& s, const std::string& what = "bag");
Fidelity parse_fidelity(const std::string& s, const std::string& what = "fidelity");

/// One cell of the results matrix plus the seed that fixes the bag's state and the sensor noise.
/// The planner stays a name: the planner registry (planners/planner_registry.hpp) is the one list
/// of planners, and a name is checked against it where the planner is made.
struct TrialSpec {
  std::string planner = "classical";  ///< planner name as on the command line
  Tips tips = Tips::kTape;
  Bag bag = Bag::kCrumpled;
  std::uint64_t seed = 0;
  Fidelity fidelity = Fidelity::kPinch;

  /// "planner/tips/bag/seed": identifies a finished trial when a sweep resumes.
  std::string key() const;
};

/// The order of records in reports: by planner, tips and bag names, then seed.
inline auto spec_order(const TrialSpec& s) {
  return std::make_tuple(s.planner, std::string(to_string(s.tips)), std::string(to_string(s.bag)),
                         s.seed);
}

/// How a trial failed (kNone when it succeeded).
enum class FailureMode {
  kNone,
  kNoGraspFound,         ///< the planner or de-noiser never produced a grasp
  kMissed,               ///< fingers closed on nothing
  kSlippedWhileClosing,  ///< film was between the fingers but squeezed out before the lift
  kSlippedWhileLifting,  ///< film held at closure, lost during the lift or hold
  kBallOnly,             ///< the pads hold the ball through the film and no film is caught (the
                         ///< bag may hang around the ball: docs/design/ball_rule.md)
  kCollision,            ///< the arm or gripper hit the table or itself
  kJointLimit,           ///< the controller stopped at a joint limit
  kTimeout,              ///< a phase of the executor ran out of time
  kUnstable,             ///< the simulation diverged (warning, NaN, runaway velocity)
};

const char* to_string(FailureMode m);
/// Throws InputError for an unknown name.
FailureMode failure_mode_from_string(const std::string& s);

/// The outcome record of one trial.
struct TrialOutcome {
  TrialSpec spec;
  bool success = false;
  FailureMode failure = FailureMode::kNone;
  std::optional<GraspPose> grasp;  ///< the de-noised grasp that was executed, in W
  double decide_time_s = 0.0;  ///< sim time from the first frame to the de-noiser's decision [s]
  std::string landed_on;     ///< ground truth at the grasp point: crease, edge, flat, ball, off_bag
  double wall_time_s = 0.0;  ///< wall-clock cost of the trial [s]
  nlohmann::json details =
      nlohmann::json::object();  ///< anything else worth keeping (ridge height, ...)
};

nlohmann::json to_json(const TrialOutcome& o);
/// Throws InputError naming the missing or malformed field.
TrialOutcome outcome_from_json(const nlohmann::json& j);

}  // namespace clearbag::trials

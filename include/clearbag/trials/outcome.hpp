#pragma once
/// What one grasp trial was and how it ended: the record written per trial to trials.jsonl.

#include <nlohmann/json.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "clearbag/core/grasp.hpp"

namespace clearbag::trials {

/// One cell of the results matrix plus the seed that fixes the bag's state and the sensor noise.
struct TrialSpec {
  std::string planner = "classical";  ///< planner name as on the command line
  std::string tips = "tape";          ///< fingertip material: "rubber" or "tape"
  std::string bag = "crumpled";       ///< bag state: "flat" or "crumpled"
  std::uint64_t seed = 0;
  std::string fidelity = "pinch";     ///< "pinch" or "full" (see docs/trials.md)

  /// "planner/tips/bag/seed": identifies a finished trial when a sweep resumes.
  std::string key() const;
};

/// How a trial failed (kNone when it succeeded).
enum class FailureMode {
  kNone,
  kNoGraspFound,          ///< the planner or de-noiser never produced a grasp
  kMissed,                ///< fingers closed on nothing
  kSlippedWhileClosing,   ///< film was between the fingers but squeezed out before the lift
  kSlippedWhileLifting,   ///< film held at closure, lost during the lift or hold
  kBallOnly,              ///< the pads hold the ball through the film and no film is caught (the
                          ///< bag may hang around the ball: docs/design/ball_rule.md)
  kCollision,             ///< the arm or gripper hit the table or itself
  kJointLimit,            ///< the controller stopped at a joint limit
  kTimeout,               ///< a phase of the executor ran out of time
  kUnstable,              ///< the simulation diverged (warning, NaN, runaway velocity)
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
  double decide_time_s = 0.0;      ///< sim time from the first frame to the de-noiser's decision [s]
  std::string landed_on;           ///< ground truth at the grasp point: crease, edge, flat, ball, off_bag
  double wall_time_s = 0.0;        ///< wall-clock cost of the trial [s]
  nlohmann::json details = nlohmann::json::object();  ///< anything else worth keeping (ridge height, ...)
};

nlohmann::json to_json(const TrialOutcome& o);
/// Throws InputError naming the missing or malformed field.
TrialOutcome outcome_from_json(const nlohmann::json& j);

}  // namespace clearbag::trials

#pragma once
/// One closed-loop trial in the MuJoCo world (target clearbag_trials_sim, built when clearbag_sim
/// exists): the grasp pipeline (pipeline/grasp_pipeline.hpp) on the simulated camera
/// (sim/sim_camera.hpp) and arm, judged by ground truth.
///
/// Fidelities (docs/trials.md):
///  - `full`: the whole loop. The arm waits at q_neutral while the camera renders the world at
///    30 Hz of sim time (physics running), the planner and de-noiser decide, then the executor
///    runs the paper's sequence from q_neutral with the PD controller at 200 Hz on the simulated
///    arm's velocity servos.
///  - `pinch` (default for sweeps): the same planner and de-noiser on frames of the settled bag
///    (a few renders, each frame with fresh sensor noise: colour noise, depth noise and dropout),
///    the arm placed at the pre-grasp by inverse kinematics, the executor from there (descend,
///    close, lift to (0.6, 0.2, 0.5) m, hold 2 s): physics only from the descent on.
/// The settled bag of a seed is made once and cached when SimTrialConfig::cache_dir is set.

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/sim/contacts.hpp"
#include "clearbag/sim/sensor_noise.hpp"
#include "clearbag/sim/sim_camera.hpp"
#include "clearbag/sim/sim_config.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/closed_loop.hpp"
#include "clearbag/trials/outcome.hpp"
#include "clearbag/trials/sweep.hpp"
#include "clearbag/trials/trial_recording.hpp"

namespace clearbag::sim {
class Renderer;
}

namespace clearbag::trials {

/// Builds a planner by name; called once per trial so that workers never share one.
using PlannerFactory = std::function<std::unique_ptr<GraspPlanner>(const std::string& name)>;

/// Settings of a simulated trial. validate() throws ConfigError naming the field.
struct SimTrialConfig {
  sim::SimConfig world;   ///< everything but bag, tips and seed (set from the spec)
  ClosedLoopConfig loop;  ///< frame rate, de-noiser, executor, reachability choice
  /// Folder of settled bag states ("" = settle afresh every trial, the library's default; the
  /// CLI's is out/sim_cache, and <out>/sim_cache for sweeps). A state loaded from the cache steps
  /// bit for bit like the freshly settled one (tendon ranges and warm start are
  /// saved; SimTrial.PinchTrialIsDeterministicPerSeedFreshOrCached). The file name hashes the
  /// world's MJCF, seed and bag (World::prepare).
  std::string cache_dir;
  int pinch_renders = 2;                ///< distinct renders of the settled bag (pinch), 1..64
  sim::SensorNoiseConfig sensor_noise;  ///< every frame's fresh noise (both fidelities)
  /// Full fidelity: a new render of the world every this many seconds of sim time; the frames in
  /// between are the latest render with fresh sensor noise (as in pinch). 0 renders every frame
  /// (~0.7 s wall each here, so a 10 s window at 30 Hz costs minutes) [s].
  double full_render_period_s = 0.5;
  double pinch_move_s = 0.05;     ///< the pre-grasp "move" when IK has put the arm there [s]
  double lifted_height_m = 0.06;  ///< film above this height over the table counts as lifted [m]
  /// Arm-table contact, or pads pressing on the table harder than this, during the execution
  /// makes the trial a `collision` (sim/contacts.hpp).
  sim::CollisionLimits collision;
  /// Profile the execution per executor phase (World::set_step_profiling): details.step_profile
  /// gets, per phase, the steps, thread CPU, MuJoCo's timers, mean/max contacts, constraint rows
  /// and solver iterations. The physics and the rest of the record are unchanged.
  bool profile_steps = false;
  void validate() const;
  /// The camera of a fidelity: settled (pinch) or live (full).
  sim::SimCameraConfig camera_config() const;
};

/// The executor's whole sequence for `grasp` run on the kinematic arm (control::KinematicRobot)
/// from the world's q_neutral (pipeline::dry_run with config.loop): "" when it ends done, else the
/// executor's abort text. The pipeline's reachability check, without physics.
std::string kinematic_dry_run(const sim::World& world, const GraspPose& grasp,
                              const SimTrialConfig& config);

/// The execution half in the simulator and its ground-truth outcome.
struct SimGraspResult {
  FailureMode failure = FailureMode::kNone;           ///< kNone: lifted and held
  nlohmann::json details = nlohmann::json::object();  ///< landed_on, transitions, n_caught, ...
  control::ExecutionResult execution;
};

/// Executes `grasp` in a prepared world (a pipeline started with the grasp: no reachability
/// choice): with place_at_pregrasp the arm is first put at the pre-grasp by inverse kinematics
/// (the pinch fidelity), else it starts where it is. The executor then runs with the PD controller
/// at 200 Hz on the simulated arm; the outcome is judged by ground truth (classify_failure with the
/// world's capture state and film heights).
SimGraspResult execute_sim_grasp(sim::World& world, const GraspPose& grasp,
                                 const SimTrialConfig& config, bool place_at_pregrasp,
                                 const CycleObserver& observer = {});

/// Runs one trial in the simulator: never throws for physics or planner trouble (unstable, no
/// grasp, unreachable) but reports it in the outcome; throws ConfigError for a bad config or
/// spec, and runtime_error when no rendering context can be made.
/// With a recording dir it writes there: frame.png (the deciding frame), overlay.png (the
/// paper-style planner overlay), clusters.png (the de-noiser's window in W), strip.png (the grasp,
/// tiles every strip_period_s), grasp.avi (the same frames, MJPG, when OpenCV can write it),
/// outcome.json.
TrialOutcome run_sim_trial(const TrialSpec& spec, const SimTrialConfig& config,
                           const PlannerFactory& planners, const TrialRecording& recording = {});

/// A TrialFunction for run_sweep (thread-safe: every call owns its world, renderer and planner).
TrialFunction make_sim_trial_function(const SimTrialConfig& config, PlannerFactory planners);

}  // namespace clearbag::trials

#pragma once
/// One closed-loop trial in the MuJoCo world (target clearbag_trials_sim, built when clearbag_sim
/// exists): the interface-level loop of closed_loop.hpp on the simulated camera and arm, judged by
/// ground truth.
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

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/sim/contacts.hpp"
#include "clearbag/sim/sim_config.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/closed_loop.hpp"
#include "clearbag/trials/outcome.hpp"
#include "clearbag/trials/sweep.hpp"

namespace clearbag::sim {
class Renderer;
}

namespace clearbag::trials {

/// Builds a planner by name; called once per trial so that workers never share one.
using PlannerFactory = std::function<std::unique_ptr<GraspPlanner>(const std::string& name)>;

/// Settings of a simulated trial. validate() throws ConfigError naming the field.
struct SimTrialConfig {
  sim::SimConfig world;              ///< everything but bag, tips and seed (set from the spec)
  ClosedLoopConfig loop;             ///< frame rate, de-noiser, executor
  /// Folder of settled bag states ("" = settle afresh every trial, the library's default; the
  /// CLI's is out/sim_cache, and <out>/sim_cache for sweeps). A state loaded from the cache steps
  /// bit for bit like the freshly settled one (tendon ranges and warm start are
  /// saved; SimTrial.PinchTrialIsDeterministicPerSeedFreshOrCached). The file name hashes the
  /// world's MJCF, seed and bag (World::prepare).
  std::string cache_dir;
  int pinch_renders = 2;             ///< distinct renders of the settled bag (pinch), 1..64
  double pinch_color_noise = 3.0;    ///< per-frame colour noise std [grey levels] (pinch)
  double pinch_depth_noise_m = 0.004;  ///< per-frame depth noise std [m] (pinch)
  double pinch_depth_dropout = 0.15;   ///< extra share of depth readings dropped per frame (pinch)
  /// Full fidelity: a new render of the world every this many seconds of sim time; the frames in
  /// between are the latest render with fresh sensor noise (as in pinch). 0 renders every frame
  /// (~0.7 s wall each here, so a 10 s window at 30 Hz costs minutes) [s].
  double full_render_period_s = 0.5;
  double pinch_move_s = 0.05;        ///< the pre-grasp "move" when IK has put the arm there [s]
  double lifted_height_m = 0.06;     ///< film above this height over the table counts as lifted [m]
  /// Arm-table contact, or pads pressing on the table harder than this, during the execution
  /// makes the trial a `collision` (sim/contacts.hpp).
  sim::CollisionLimits collision;
  /// Prefer a grasp the arm can carry through: the de-noiser's decision is first tried by a dry
  /// run of the executor's whole sequence (pre-grasp, descend, close on a 6 mm object, lift to the
  /// lift pose, hold) on the kinematic arm from q_neutral (no physics, 0.02-0.09 s wall); when that
  /// run fails (e.g. the wrist at a joint limit on the way to the lift pose), the de-noiser's
  /// other clusters with at least reachable_min_cluster members are tried, biggest first, and the
  /// first that passes is executed instead. When none passes the decision stands.
  /// `details.reachability` records what was tried. False: the decision as it is.
  bool prefer_reachable = true;
  /// Profile the execution per executor phase (World::set_step_profiling): details.step_profile
  /// gets, per phase, the steps, thread CPU, MuJoCo's timers, mean/max contacts, constraint rows
  /// and solver iterations. The physics and the rest of the record are unchanged.
  bool profile_steps = false;
  int reachable_min_cluster = 5;  ///< least members of an alternative cluster (>= 1)
  void validate() const;
};

/// Size of the quantile tables of the sensor noise (16-bit draws).
inline constexpr int kNoiseTableSize = 65536;

/// What the sensor noise keeps between frames: the normal-quantile tables scaled to the config's
/// sigmas (rebuilt only when a sigma changes), so a 30 Hz stream allocates and draws no fields.
struct SensorNoiseBuffers {
  std::vector<std::int16_t> color_table;  ///< round(sigma_c * z_k) [grey levels]
  std::vector<float> depth_table;         ///< sigma_d * z_k [m]
  /// z_k = Phi^-1((k + 0.5) / 65536), the standard normal quantiles of 65536 equal-probability bins.
  void prepare(double color_sigma, double depth_sigma_m);

 private:
  double color_sigma_ = -1.0, depth_sigma_m_ = -1.0;
};

/// The frame b (colour CV_8UC3, depth CV_32FC1 in m or empty) with fresh sensor noise, as every
/// pinch and full-fidelity frame gets it: colour saturate(b + round(N(0, pinch_color_noise))) per
/// channel, depth max(b + N(0, pinch_depth_noise_m), 0) where b > 0 and a uniform draw >=
/// pinch_depth_dropout, else 0 (invalid). Every frame takes 64 bits from rng (two draws) to seed
/// its own xoshiro256** stream; each colour channel takes 16 fresh bits of it, each depth pixel
/// 32 (16 for the noise, 16 for the dropout); a normal draw is the quantile table's entry at the
/// 16-bit index (normals with 65536 equal-probability levels, |z| <= 4.33). So the noise is a
/// function of rng's state alone, independent between pixels and frames (tests: SensorNoise.*).
/// Returns fresh images (stamp, intrinsics, camera model of b). Throws InputError for other types.
RgbdFrame with_sensor_noise(const RgbdFrame& b, const SimTrialConfig& config, cv::RNG& rng, SensorNoiseBuffers& buffers);

/// The executor's whole sequence for `grasp` run on the kinematic arm (control::KinematicRobot)
/// from the world's q_neutral, closing on a 6 mm wide object: "" when it ends done, else the
/// executor's abort reason. A reachability check without physics (SimTrialConfig::prefer_reachable).
std::string kinematic_dry_run(const sim::World& world, const GraspPose& grasp, const SimTrialConfig& config);

/// What a recorded trial writes (demo, `sim trial --record DIR`).
struct TrialRecording {
  std::string dir;                   ///< output folder ("" = no recording)
  double strip_period_s = 1.0;       ///< sim time between frames of the grasp strip [s]
  int strip_width_px = 320;          ///< width of one strip tile [px]
};

/// The execution half in the simulator and its ground-truth outcome.
struct SimGraspResult {
  FailureMode failure = FailureMode::kNone;  ///< kNone: lifted and held
  nlohmann::json details = nlohmann::json::object();  ///< landed_on, transitions, n_caught, ...
  control::ExecutionResult execution;
};

/// Executes `grasp` in a prepared world: with place_at_pregrasp the arm is first put at the
/// pre-grasp by inverse kinematics (the pinch fidelity), else it starts where it is. The executor
/// then runs with the PD controller at 200 Hz on the simulated arm; the outcome is judged by
/// ground truth (classify_failure with the world's capture state and film heights).
SimGraspResult execute_sim_grasp(sim::World& world, const GraspPose& grasp, const SimTrialConfig& config,
                                 bool place_at_pregrasp, const CycleObserver& observer = {});

/// Runs one trial in the simulator: never throws for physics or planner trouble (unstable, no
/// grasp, unreachable) but reports it in the outcome; throws ConfigError for a bad config or
/// spec, and runtime_error when no rendering context can be made.
/// With a recording dir it writes there: frame.png (the deciding frame), overlay.png (the
/// paper-style planner overlay), clusters.png (the de-noiser's window in W), strip.png (the grasp,
/// tiles every strip_period_s), grasp.avi (the same frames, MJPG, when OpenCV can write it),
/// outcome.json.
TrialOutcome run_sim_trial(const TrialSpec& spec, const SimTrialConfig& config,
                           const PlannerFactory& planners, const TrialRecording& recording = {});

/// The full fidelity's camera, as run_sim_trial perceives with it: a render of `world` every
/// config.full_render_period_s of sim time (render seeds seed * 1000003 + k), fresh sensor noise
/// on every frame from a cv::RNG seeded with seed * 31 + 7, stamped with world.time_s(). Called
/// at the same world times in the same world, it returns the same frames bit for bit: the ROS sim
/// node (clearbag_sim_node, world: mujoco) streams these. world and renderer must outlive it;
/// config is copied. When render_wall_s is given, the wall time spent rendering is added to it.
std::unique_ptr<Camera> make_full_fidelity_camera(const sim::World& world, sim::Renderer& renderer,
                                                  const SimTrialConfig& config, std::uint64_t seed,
                                                  double* render_wall_s = nullptr);

/// A TrialFunction for run_sweep (thread-safe: every call owns its world, renderer and planner).
TrialFunction make_sim_trial_function(const SimTrialConfig& config, PlannerFactory planners);

/// Plot of the de-noiser's window (grasp points in W, coloured by cluster, the decision as a
/// cross with its angle) as a BGR image of size_px x size_px.
cv::Mat draw_clusters_plot(const PerceptionResult& perception, int size_px = 600);

}  // namespace clearbag::trials

#pragma once
/// One closed-loop grasp, written once against the interfaces (Camera, Robot, GraspPlanner, the
/// de-noiser and the grasp executor) so that the simulator, the kinematic robot and the ROS nodes
/// run the same code:
///
///   perceive: frames at frame_rate_hz (the robot's clock) -> planner -> pixel-to-W mapping
///             (frame.camera_model) -> the best proposal of each frame into the de-noiser
///             -> decision (early, or when the window is full, or forced at max_perceive_s)
///   execute:  GraspExecutor (open, pre-grasp, descend, close with a force limit, lift to
///             (0.6, 0.2, 0.5) m, hold 2 s), tracked by the PD controller at the robot's period
///
/// The two halves are separate functions so that a caller can perceive without a robot (the
/// simulator's `pinch` fidelity renders a settled bag and places the arm by inverse kinematics)
/// and so that the ROS behaviour can feed the same de-noiser from its own callbacks.
///
/// How a trial ended is judged by classify_failure() from evidence (executor log, and ground truth
/// where a simulator provides it): a pure function, tested on hand-made evidence.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/trials/outcome.hpp"

namespace clearbag::trials {

/// Settings of the closed loop. validate() throws ConfigError naming the field.
struct ClosedLoopConfig {
  double frame_rate_hz = 30.0;        ///< camera frames per second of robot (sim) time [Hz]
  /// Frames are taken for at most this long [s] (robot time); then the de-noiser is forced to
  /// decide on what it has (decide_now). Default: the paper's 10 s window plus one frame.
  double max_perceive_s = 10.05;
  double max_execute_s = 90.0;        ///< executor run limit [s] (robot time)
  control::DenoiserConfig denoiser;   ///< window 10 s (paper), early decision on
  control::ExecutorConfig executor;   ///< the paper's sequence, PD gains and limits inside
  void validate() const;
};

/// A camera made of two functions: each next_frame() asks `clock` for the time and returns
/// `make(stamp)` with that stamp (nullopt when make returns an empty image). For the kinematic
/// robot with synthetic frames, and for any source that renders on demand.
class FunctionCamera final : public Camera {
 public:
  FunctionCamera(std::function<double()> clock, std::function<RgbdFrame(double stamp_s)> make,
                 std::string name = "function")
      : clock_(std::move(clock)), make_(std::move(make)), name_(std::move(name)) {}
  std::optional<RgbdFrame> next_frame() override {
    const double t = clock_();
    RgbdFrame f = make_(t);
    if (f.color_bgr.empty()) return std::nullopt;
    f.stamp_s = t;
    return f;
  }
  std::string name() const override { return name_; }

 private:
  std::function<double()> clock_;
  std::function<RgbdFrame(double)> make_;
  std::string name_;
};

/// What the perception half saw and decided.
struct PerceptionResult {
  std::optional<control::DenoiseDecision> decision;  ///< empty: no grasp found
  double decide_time_s = 0.0;   ///< robot time from the first frame to the decision [s]
  int frames = 0;               ///< frames planned on
  int frames_with_grasp = 0;    ///< frames whose best proposal had a pose in W
  std::map<std::string, int> no_grasp_reasons;  ///< planner reasons, counted per frame
  std::vector<control::GraspCluster> clusters;  ///< the de-noiser's partition at the decision
  std::vector<std::pair<GraspPose, double>> window;  ///< proposals (pose, stamp) at the decision
  std::optional<RgbdFrame> last_frame;  ///< the frame of the decision (for overlays)
  PlanResult last_plan;                 ///< the planner's result on that frame
  double planner_wall_s = 0.0;          ///< wall time spent in the planner [s]
};

/// Called with each frame and the planner's result on it (recorders, GUIs). May be empty.
using FrameObserver = std::function<void(const RgbdFrame&, const PlanResult&)>;

/// Perception: takes frames until the de-noiser decides. When `hold_robot` is given it is the
/// clock: between frames it is stepped (zero joint velocity, gripper open) until its time reaches
/// the next frame time, as a real camera and arm run side by side; without it the frames' own
/// stamps are the clock. Stops early when the camera yields no frame. Never throws for planner
/// "no grasp"; rethrows a planner's InputError for a frame that fails validation.
PerceptionResult perceive(Camera& camera, GraspPlanner& planner, const ClosedLoopConfig& config,
                          Robot* hold_robot = nullptr, const FrameObserver& observer = {});

/// Called once per control cycle of the execution with the executor's command and the state it
/// was computed from (recorders, ground-truth bookkeeping). May be empty.
using CycleObserver = control::CycleObserver;

/// Execution: control::run_grasp with the paper's executor (config.executor) on the robot until
/// done, aborted, the robot stops or config.max_execute_s passes; `observer` sees every cycle.
control::ExecutionResult execute(Robot& robot, const GraspPose& grasp, const ClosedLoopConfig& config,
                                 const CycleObserver& observer = {});

/// Evidence about how a trial ended; the fields a simulator cannot know stay at their defaults.
struct TrialEvidence {
  bool grasp_found = true;          ///< the de-noiser decided on a grasp
  bool unstable = false;            ///< the simulation diverged
  bool executor_done = false;       ///< the executor reached `done`
  control::ExecutorPhase abort_phase = control::ExecutorPhase::kIdle;  ///< phase it aborted from
  std::string abort_reason;         ///< executor (or run_grasp) abort reason
  int joint_limit_cycles = 0;       ///< control cycles stopped at a joint limit
  bool collision = false;           ///< arm or gripper hit the table or itself (ground truth)
  /// Ground truth, when a simulator provides it (all unset on a real or kinematic robot):
  std::optional<bool> film_caught_at_close;  ///< some film was caught when the fingers closed
  std::optional<bool> film_held_at_lift;     ///< film still caught when the lift began
  std::optional<bool> lifted_and_held;       ///< the bag is up and held at the end
  std::optional<bool> ball_only;             ///< the ball (through the film) is held, no film caught
};

/// The failure mode (kNone = success). Order of precedence: unstable, no grasp found, ground
/// truth (ball only, missed, slipped while closing / lifting) when known, then the executor's own
/// judgement (joint limit, timeout, collision, missed from "closed on nothing", slipped from
/// "lost the object"). Success needs the executor done and, where known, the bag lifted and held.
FailureMode classify_failure(const TrialEvidence& e);

/// The phase the executor aborted from (kIdle if it did not abort), from its transition log.
control::ExecutorPhase aborted_from(const std::vector<control::PhaseTransition>& log);

}  // namespace clearbag::trials

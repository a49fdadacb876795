#pragma once
/// One closed-loop grasp on any Camera and Robot: the grasp pipeline of pipeline/grasp_pipeline.hpp
/// (perceive, the reachability choice, execute), plus the two halves on their own for callers that
/// perceive without a robot or execute a given grasp, and the classification of how a trial ended.
///
/// How a trial ended is judged by classify_failure() from typed evidence (the executor's abort
/// reason as an enum, and ground truth where a simulator provides it): a pure function, tested on
/// hand-made evidence. No text is read: an abort message may be reworded freely.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"
#include "clearbag/trials/outcome.hpp"

namespace clearbag::trials {

/// Settings of the closed loop: the pipeline's (frame rate, perception limit, de-noiser,
/// executor, reachability choice).
using ClosedLoopConfig = pipeline::PipelineConfig;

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
using PerceptionResult = pipeline::Perception;

/// Called with each frame and the planner's result on it (recorders, GUIs). May be empty.
using FrameObserver = std::function<void(const RgbdFrame&, const PlanResult&)>;

/// Perception alone (the pipeline run until its decision): takes frames until the de-noiser
/// decides. When `hold_robot` is given it is the clock: between frames it is stepped (zero joint
/// velocity, gripper open) until its time reaches the next frame time, as a real camera and arm run
/// side by side; without it the frames' own stamps are the clock. Stops early when the camera
/// yields no frame. Never throws for planner "no grasp"; rethrows a planner's InputError for a
/// frame that fails validation.
PerceptionResult perceive(Camera& camera, GraspPlanner& planner, const ClosedLoopConfig& config,
                          Robot* hold_robot = nullptr, const FrameObserver& observer = {});

/// Called once per control cycle of the execution with the executor's command and the state it
/// was computed from (recorders, ground-truth bookkeeping). May be empty.
using CycleObserver = control::CycleObserver;

/// Execution alone (the pipeline started with `grasp`, no reachability choice): the paper's
/// executor (config.executor) on the robot until done, aborted, the robot stops or
/// config.max_execute_s passes; `observer` sees every cycle.
control::ExecutionResult execute(Robot& robot, const GraspPose& grasp,
                                 const ClosedLoopConfig& config,
                                 const CycleObserver& observer = {});

/// Evidence about how a trial ended; the fields a simulator cannot know stay at their defaults.
struct TrialEvidence {
  bool grasp_found = true;     ///< the de-noiser decided on a grasp
  bool unstable = false;       ///< the simulation diverged
  bool executor_done = false;  ///< the executor reached `done`
  control::ExecutorPhase abort_phase = control::ExecutorPhase::kIdle;  ///< phase it aborted from
  control::AbortReason abort = control::AbortReason::kNone;  ///< the executor's typed reason
  int joint_limit_cycles = 0;  ///< control cycles stopped at a joint limit
  bool collision = false;      ///< arm or gripper hit the table or itself (ground truth)
  /// Ground truth, when a simulator provides it (all unset on a real or kinematic robot):
  std::optional<bool> film_caught_at_close;  ///< some film was caught when the fingers closed
  std::optional<bool> film_held_at_lift;     ///< film still caught when the lift began
  std::optional<bool> lifted_and_held;       ///< the bag is up and held at the end
  std::optional<bool> ball_only;  ///< the ball (through the film) is held, no film caught
};

/// The evidence an execution gives by itself (done, abort phase and reason, joint-limit cycles).
TrialEvidence evidence_from_execution(const control::ExecutionResult& execution);

/// The failure mode (kNone = success). Order of precedence: unstable, no grasp found, collision,
/// ground truth (ball only, missed, slipped while closing / lifting) when known, then the
/// executor's own judgement (lost while lifting or holding: slipped while lifting; closed on
/// nothing: missed; a move that did not arrive after more than 20 cycles at a joint limit: joint
/// limit; anything else: timeout). Success needs the executor done and, where known, the bag
/// lifted and held.
FailureMode classify_failure(const TrialEvidence& e);

/// The phase the executor aborted from (kIdle if it did not abort), from its transition log.
control::ExecutorPhase aborted_from(const std::vector<control::PhaseTransition>& log);

}  // namespace clearbag::trials

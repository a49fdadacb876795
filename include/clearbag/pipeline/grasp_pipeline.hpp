#pragma once
/// The grasp pipeline: the one object that turns camera frames (or a planner's proposals) and joint
/// states into joint velocity and gripper commands, on every robot (the in-process simulation, the
/// kinematic robot, the Sawyer or the simulated one behind ROS).
///
///   perceive: the best proposal of each frame (planner -> pixel-to-W mapping) into the de-noiser;
///             the arm holds still (zero velocity, gripper open) until it decides (early, or
///             when the window is full, or forced max_perceive_s after the first frame)
///   choose:   the decided cluster, or when a kinematic dry run of the whole sequence from the
///             measured joint state fails, the biggest other cluster whose dry run passes
///   execute:  the GraspExecutor (open, pre-grasp, descend, close with the force limit, lift, hold)
///             at the robot's control period
///   outcome:  what the robot itself observes: done, no grasp found, or aborted with a typed reason
///
/// Steppable: step(joint_state) once per control cycle computes that cycle's command and never
/// waits; frames (add_frame) or proposals (add_proposal) are handed in between cycles by whoever
/// receives them. run_pipeline() is the blocking loop over a Robot and a Camera. The choice runs
/// once, in the cycle of the decision (one dry run costs 0.02-0.09 s of wall time; a robot with
/// its own command thread, as the ROS one, keeps publishing meanwhile).

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/kinematics.hpp"
#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"

namespace clearbag::pipeline {

/// The reachability choice. validate() throws ConfigError naming the field.
struct ReachabilityConfig {
  /// Dry-run the decision on the kinematic arm and fall back to another cluster when it fails.
  /// False: the decision is executed as it is.
  bool enabled = true;
  int min_cluster_size = 5;  ///< least members of an alternative cluster (>= 1)
  /// What the dry run's fingers close on [m]: film caught between the pads (the sim's 6 mm).
  double object_width_m = 0.006;
  /// The dry run's pre-grasp move lasts at least this long [s]: the move from the arm's resting
  /// configuration, also when the executor's own is shorter (an arm placed at the pre-grasp).
  double min_move_duration_s = 8.0;
  void validate() const;
};

/// Settings of the pipeline. validate() throws ConfigError naming the field.
struct PipelineConfig {
  double frame_rate_hz = 30.0;  ///< camera frames per second of robot time [Hz] (run_pipeline)
  /// Perception lasts at most this long after the first frame [s]; then the de-noiser is forced to
  /// decide on what it has. Default: the paper's 10 s window plus one and a half frames.
  double max_perceive_s = 10.05;
  double max_execute_s = 90.0;       ///< execution time limit [s] (robot time)
  control::DenoiserConfig denoiser;  ///< window 10 s (paper), early decision on
  control::ExecutorConfig executor;  ///< the paper's sequence, PD gains and limits inside
  ReachabilityConfig reachability;
  void validate() const;
};

/// Where the pipeline is.
enum class PipelinePhase { kIdle, kPerceiving, kExecuting, kFinished };
/// "idle", "perceiving", "executing", "finished".
const char* to_string(PipelinePhase phase);

/// How a run ended, as the robot observes it (kRunning until then).
enum class PipelineResult { kRunning, kGraspDone, kNoGraspFound, kAborted };
/// "running", "grasp_done", "no_grasp_found", "aborted".
const char* to_string(PipelineResult result);

/// What perception saw and decided.
struct Perception {
  std::optional<control::DenoiseDecision> decision;  ///< empty: no grasp found
  double decide_time_s = 0.0;  ///< from the first frame to the decision [s] (frame stamps)
  int frames = 0;              ///< frames (or proposal sets) handed in
  int frames_with_grasp = 0;   ///< of those, with a best proposal that has a pose in W
  std::map<std::string, int> no_grasp_reasons;       ///< per frame
  std::vector<control::GraspCluster> clusters;       ///< the de-noiser's partition at the end
  std::vector<std::pair<GraspPose, double>> window;  ///< proposals (pose, stamp) at the end
  std::optional<RgbdFrame> last_frame;               ///< the last frame planned (add_frame only)
  PlanResult last_plan;                              ///< the planner's result on it
  double planner_wall_s = 0.0;                       ///< wall time spent in the planner [s]
};

/// One dry run of the reachability choice.
struct ReachabilityTry {
  GraspPose grasp;
  int cluster_size = 0;
  control::AbortReason abort = control::AbortReason::kNone;  ///< kNone: the dry run ended done
  std::string message;                                       ///< its abort text ("" when done)
};

/// The grasp chosen for execution.
struct Choice {
  GraspPose grasp;
  bool replaced = false;               ///< another cluster than the decision's
  std::vector<ReachabilityTry> tried;  ///< empty when the check is off
  double wall_s = 0.0;                 ///< wall time of the dry runs [s]
};

/// This cycle's command.
struct PipelineCommand {
  JointVector qdot_rad_s = JointVector::Zero();  ///< finite, within limits
  GripperCommand gripper;
  PipelinePhase phase = PipelinePhase::kIdle;  ///< after this cycle
  control::ExecutorCommand executor;  ///< the executor's command (phase kIdle before executing)
  bool executing = false;             ///< the executor computed this cycle
  bool finished = false;
};

/// The outcome.
struct PipelineOutcome {
  PipelineResult result = PipelineResult::kRunning;
  control::AbortReason abort = control::AbortReason::kNone;
  std::optional<Choice> choice;        ///< set once a grasp was chosen
  control::ExecutionResult execution;  ///< the executor's record (cycles, transitions, ...)
};

/// The pipeline. Const model and config; the de-noiser, the executor and the records are its state.
class GraspPipeline {
 public:
  /// Validates the config (throws ConfigError).
  GraspPipeline(const control::ArmModel& model, const PipelineConfig& config);

  /// Begins a run at robot time t_s [s]: clears everything, perceiving.
  void start(double t_s);
  /// Begins a run that executes `grasp` as given (no perception, no reachability choice).
  void start_with_grasp(const GraspPose& grasp, double t_s);

  /// True when a frame is due at robot time t_s [s] (the first at once, then a fixed grid of
  /// 1 / frame_rate_hz from the first frame).
  bool frame_due(double t_s) const;
  /// Plans one frame and hands its best proposal to the de-noiser (add_plan). Rethrows the
  /// planner's InputError for a frame that fails validation.
  void add_frame(const RgbdFrame& frame, GraspPlanner& planner);
  /// A planner's result on a frame (proposals without a pose are mapped with frame.camera_model).
  void add_plan(const RgbdFrame& frame, PlanResult plan);
  /// The best proposal of one frame planned elsewhere (a vision node): with a pose in W it goes to
  /// the de-noiser, without one it counts as "not_mappable". Ignored unless perceiving.
  void add_proposal(const GraspProposal& best);
  /// A frame planned elsewhere that had no grasp (stamp_s: the frame's).
  void add_no_grasp(const std::string& reason, double stamp_s);
  /// Ends perception when robot time t_s [s] is max_perceive_s past the first frame (or past the
  /// start, before any frame). step() calls it first.
  void check_perception_time(double t_s);
  /// Ends perception now: a forced decision on what the de-noiser holds, or no grasp.
  void end_perception();
  /// True once perceiving has ended by a decision (or end_perception()).
  bool decided() const { return perception_.decision.has_value(); }
  /// True once perceiving has ended (decided, forced, or no frames left).
  bool perception_over() const { return perception_over_; }

  /// The reachability choice from the joint configuration q_start_rad [rad] (dry runs on the
  /// kinematic arm). step() calls it in the cycle of the decision with the measured state; a caller
  /// that places the arm itself afterwards (the pinch simulation) calls it first. Needs decided().
  const Choice& choose(const JointVector& q_start_rad);

  /// One control cycle. Never throws; allocates only in the cycle of the choice and at the end.
  PipelineCommand step(const JointState& state) noexcept;
  /// The robot stopped taking commands at t_s [s]: the run ends, aborted (kRobotStopped).
  void robot_stopped(double t_s);
  /// Sets the executor's control period [s] (the robot's). False if not in (0, 0.1].
  bool set_control_period(double period_s) noexcept {
    return executor_.set_control_period(period_s);
  }

  PipelinePhase phase() const { return phase_; }
  bool finished() const { return phase_ == PipelinePhase::kFinished; }
  const Perception& perception() const { return perception_; }
  const PipelineOutcome& outcome() const { return outcome_; }
  const control::GraspExecutor& executor() const { return executor_; }
  /// The de-noiser as it is now (its window and clusters while perceiving: the node's markers).
  const control::Denoiser& denoiser() const { return denoiser_; }
  const PipelineConfig& config() const { return config_; }

 private:
  void begin_execution(double t_s);
  void finish(PipelineResult result, double t_s);
  void note_frame(double stamp_s);

  control::ArmModel model_;
  PipelineConfig config_;
  control::Denoiser denoiser_;
  control::GraspExecutor executor_;
  PipelinePhase phase_ = PipelinePhase::kIdle;
  Perception perception_;
  PipelineOutcome outcome_;
  bool perception_over_ = false;  ///< decided, forced or out of frames
  std::optional<double> t_first_frame_s_;
  double t_last_frame_s_ = 0.0;
  double t_start_s_ = 0.0, t_execute_s_ = 0.0, t_last_s_ = 0.0;
  GripperCommand last_gripper_;
};

/// One dry run: the executor's whole sequence for `grasp` (its pre-grasp move at least
/// reachability.min_move_duration_s long) on the kinematic arm from q_start_rad, closing on an
/// object reachability.object_width_m wide; abort kNone when it ends done.
ReachabilityTry dry_run(const control::ArmModel& model, const PipelineConfig& config,
                        const JointVector& q_start_rad, const GraspPose& grasp,
                        int cluster_size = 0);

/// The arm-holding cycles of perception and each executing cycle, for recorders and ground-truth
/// bookkeeping (control::CycleObserver: the executor's command and the state it came from).
struct PipelineObservers {
  /// Each frame planned and the planner's result on it. May be empty.
  std::function<void(const RgbdFrame&, const PlanResult&)> frame;
  control::CycleObserver execute_cycle;  ///< each executing cycle. May be empty.
};

/// How far run_pipeline() goes.
enum class RunUntil {
  kFinished,  ///< the outcome
  kDecided,   ///< perception is over (the robot at the cycle of the decision, nothing executed)
};

/// The blocking loop: (re)starts the pipeline at the robot's time when `restart`, then runs it, one
/// step per control cycle, taking a frame from `camera` whenever one is due (none: perception
/// ends), until it finishes (or `until`) or the robot stops. Without a camera, a pipeline already
/// decided (or started with a grasp) is stepped from where it is. Returns the outcome.
const PipelineOutcome& run_pipeline(GraspPipeline& pipeline, Robot& robot, Camera* camera,
                                    GraspPlanner* planner, const PipelineObservers& observers = {},
                                    bool restart = true, RunUntil until = RunUntil::kFinished);

/// Perception without a robot (a settled scene): frames from `camera` until the de-noiser decides,
/// the camera yields none, or a frame comes max_perceive_s after the first; their stamps are the
/// clock. Starts the pipeline at the first frame's stamp.
void perceive_without_robot(GraspPipeline& pipeline, Camera& camera, GraspPlanner& planner,
                            const PipelineObservers& observers = {});

}  // namespace clearbag::pipeline

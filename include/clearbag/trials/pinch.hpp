#pragma once
/// Scripted pinches: the arm placed above a grasp pose by inverse kinematics, then a physical
/// descent, closure, lift and hold, and the outcome by ground truth. Used by `clearbag sim
/// calibrate` and by the trials' `pinch` fidelity. An experiment that drives the simulated arm with
/// the executor's motions (control::ExecutorConfig, trajectories), so it lives on the trials side:
/// the world itself never includes the controller. In namespace sim, beside the World it drives.

#include <optional>
#include <random>
#include <string>

#include "clearbag/control/executor.hpp"
#include "clearbag/core/grasp.hpp"
#include "clearbag/sim/grasp_outcome.hpp"
#include "clearbag/sim/world.hpp"

namespace clearbag::sim {

/// Timing of a scripted pinch [s] and heights [m].
struct PinchScript {
  double approach_height_m = 0.06;  ///< pre-grasp above the grasp point [m]
  double descend_speed_m_s = 0.12;  ///< [m/s]
  double touch_height_m = 0.015;    ///< the last part of the descent is slow ... [m]
  double touch_speed_m_s = 0.03;    ///< ... at this speed [m/s]
  double close_time_s = 0.8;        ///< time allowed for closing [s]
  /// The lift is the trials' executor's (control::ExecutorConfig): a cubic in time with zero
  /// velocity at both ends, position and yaw, from the tool pose after closing to the lift pose,
  /// lasting lift_duration_s or longer where the cubic's peak speeds (1.5 x distance / duration)
  /// would exceed the executor's max_linear/angular_speed. The defaults are the executor's.
  double lift_duration_s = control::ExecutorConfig{}.lift_duration_s;           ///< [s]
  Eigen::Vector3d lift_position_m = control::ExecutorConfig{}.lift_position_m;  ///< E in W [m]
  double lift_theta_rad = control::ExecutorConfig{}.lift_theta_rad;  ///< yaw at the lift pose [rad]
  double max_linear_speed_m_s = control::ExecutorConfig{}.max_linear_speed_m_s;        ///< [m/s]
  double max_angular_speed_rad_s = control::ExecutorConfig{}.max_angular_speed_rad_s;  ///< [rad/s]
  /// The grasp's half turn chosen for the lift, as the executor's turn_before_carrying (off, the
  /// default: R_WG_from_yaw(theta) as given, as every committed calibration).
  bool turn_before_carrying = control::ExecutorConfig{}.turn_before_carrying;
  double hold_time_s = 2.0;        ///< hold at the top [s] (the paper's criterion: held 2 s)
  double success_height_m = 0.06;  ///< film above this height above the table counts as lifted [m]
  /// Stop as soon as the outcome cannot change any more: nothing is caught (at closure, or
  /// everything slipped during the lift) and the pads do not hold the ball. The outcome is the one
  /// the full script would give (success and ball_only need caught film or the ball between the
  /// pads); lifted_fraction and sim_s are those of the moment it stopped.
  bool stop_when_decided = true;
};

struct PinchResult {
  GraspOutcome outcome = GraspOutcome::kUnstable;
  SpotLabel label = SpotLabel::kOffBag;  ///< what was under the grasp point at the start
  bool caught_at_close = false;
  /// When the catch was decided, since the pinch began [s]; negative if never (the faces stopped
  /// on the ball). Over the ball it comes late, in the lift or the hold, once the ball has crept
  /// out from between the faces.
  double decided_after_s = -1;
  double ridge_height_m = 0;  ///< highest film between the faces when the catch was decided
  double fold_height_m = 0;   ///< drag fold at the decision (CaptureState::fold_height_m) [m]
  std::vector<double> zone_heights_m;  ///< CaptureState::zone_heights_m at the decision [m]
  int n_caught = 0, n_slipped = 0;
  /// CaptureState's holding diagnostics at the end (max_load_to_cap, slide_steps, max_slide_m).
  double max_load_to_cap = 0, max_slide_m = 0;
  long slide_steps = 0;
  double lifted_fraction = 0;  ///< share of film particles above success_height at the end
  bool ball_held = false;      ///< the ball between the pads at the end
  double sim_s = 0, wall_s = 0;
  /// WorldStatus::peak_speed over the pinch, with its DoF [m/s, rad/s for the arm's hinges].
  double peak_speed = 0;
  int peak_speed_dof = -1;
  std::string unstable_reason;
};

/// Joint angles [rad] that put the tool point E at X_WE_target (damped least squares on MuJoCo's
/// kinematics, a private mjData: the world is not touched). nullopt when it does not converge to
/// 0.5 mm / 0.01 rad within the joint limits.
std::optional<JointVector> solve_ik(const World& world, const Eigen::Isometry3d& X_WE_target,
                                    const JointVector& q_seed);

/// Drives the arm's velocity servos so that E tracks X_WE_target for `duration_s` (resolved-rate
/// loop at 200 Hz on mj_jacSite, gain 10/s, plus the feed-forward linear velocity v_ff_W [m/s]
/// and angular velocity w_ff_W [rad/s], both in W).
/// Returns false if the world went unstable.
bool servo_tool_to(World& world, const Eigen::Isometry3d& X_WE_target, double duration_s,
                   const Eigen::Vector3d& v_ff_W = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& w_ff_W = Eigen::Vector3d::Zero());

/// Spots of the calibration: flat film, a raised crease, the sealed edge, over the ball.
enum class PinchSpot { kFlat, kCrease, kEdge, kBall };
std::string to_string(PinchSpot s);
PinchSpot parse_pinch_spot(const std::string& s);  ///< flat|crease|edge|ball, else ConfigError

/// A grasp at a random spot of the given kind on the world's current bag (grasp height: the
/// paper's z_W = -0.015 m; theta along the crease or edge, random on flat film and the ball).
/// nullopt when the bag has no such spot (e.g. no crease on a flat bag).
std::optional<GraspPose> choose_spot(const World& world, PinchSpot spot, std::mt19937_64& rng);

/// The scripted pinch at `grasp` (G = the grasp point at pad-centre height; theta the line to
/// pinch). The world must be prepared; the arm is placed at the pre-grasp by IK.
PinchResult run_scripted_pinch(World& world, const GraspPose& grasp,
                               const PinchScript& script = {});

}  // namespace clearbag::sim

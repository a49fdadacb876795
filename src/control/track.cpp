#include "clearbag/control/track.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

namespace {
void require(bool ok, const std::string& field, const std::string& expected, double got) {
  if (!ok) {
    std::ostringstream m;
    m << field << ": expected " << expected << ", got " << got;
    throw InputError(m.str());
  }
}
}  // namespace

void TrackRequest::validate() const {
  require(std::isfinite(goal.p_WG.x()), "goal x", "a finite position in m", goal.p_WG.x());
  require(std::isfinite(goal.p_WG.y()), "goal y", "a finite position in m", goal.p_WG.y());
  require(std::isfinite(goal.p_WG.z()), "goal z", "a finite position in m", goal.p_WG.z());
  require(std::isfinite(goal.theta_rad), "goal theta", "a finite angle in rad", goal.theta_rad);
  require(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 600.0, "duration",
          "(0, 600] s", duration_s);
  require(std::isfinite(rate_hz) && rate_hz >= 10.0 && rate_hz <= 2000.0, "rate", "10..2000 Hz",
          rate_hz);
  require(std::isfinite(settle_s) && settle_s >= 0.0 && settle_s <= 600.0, "settle", "[0, 600] s",
          settle_s);
  require(std::isfinite(position_tolerance_m) && position_tolerance_m > 0.0, "position_tolerance_m",
          "> 0 m", position_tolerance_m);
  require(std::isfinite(angle_tolerance_rad) && angle_tolerance_rad > 0.0, "angle_tolerance_rad",
          "> 0 rad", angle_tolerance_rad);
}

TrackResult track_goal(const ArmModel& model, const JointVector& q_start, const TrackRequest& req) {
  req.validate();
  TrackResult res;
  ControllerConfig ccfg = req.controller;
  ccfg.period_s = 1.0 / req.rate_hz;
  KinematicRobotConfig rcfg = req.robot;
  rcfg.period_s = ccfg.period_s;
  PdController controller(model, ccfg);
  KinematicRobot robot(model, q_start, rcfg);
  res.velocity_limits_rad_s = controller.velocity_limits();

  const Eigen::Isometry3d X_start = tool_pose(model, robot.q_true());
  res.X_WE_goal.translation() = req.goal.p_WG;
  res.X_WE_goal.linear() =
      top_down_rotation_within_wrist_range(req.goal.theta_rad, X_start.linear(), robot.q_true()[6],
                                           model.lower_rad[6], model.upper_rad[6]);
  res.X_WE_final = X_start;
  res.q_final_rad = robot.q_true();

  // plain reachability checks before moving
  const double dist = (req.goal.p_WG - model.p_W_shoulder).norm();
  if (dist > model.max_reach_m) {
    std::ostringstream m;
    m << "goal unreachable: it is " << dist
      << " m from the shoulder, beyond the arm's reach of at most " << model.max_reach_m << " m";
    res.failure = m.str();
    return res;
  }
  if (req.goal.p_WG.z() < ccfg.floor_z_m) {
    std::ostringstream m;
    m << "goal unreachable: z = " << req.goal.p_WG.z() << " m is below the workspace floor "
      << ccfg.floor_z_m << " m";
    res.failure = m.str();
    return res;
  }

  const PoseTrajectory traj(X_start, res.X_WE_goal, robot.time_s(), req.duration_s);
  const double t_end = traj.t_end_s() + req.settle_s;
  const int settle_cycles = std::max(1, static_cast<int>(std::lround(0.1 * req.rate_hz)));
  int within = 0;
  const JointVector& limit = controller.velocity_limits();
  while (true) {
    const JointState s = robot.read_state();
    const ControlOutput out = controller.update(s.q_rad, s.stamp_s, traj.sample(s.stamp_s));
    ++res.status_counts[static_cast<int>(out.status)];
    ++res.steps;
    if (!out.qdot_rad_s.allFinite()) res.any_non_finite_command = true;
    res.max_abs_qdot_rad_s = res.max_abs_qdot_rad_s.cwiseMax(out.qdot_rad_s.cwiseAbs());
    res.max_joint_speed_ratio = std::max(res.max_joint_speed_ratio, out.speed_ratio);
    res.max_tracking_position_error_m =
        std::max(res.max_tracking_position_error_m, out.position_error_m);
    res.max_tracking_angle_error_rad =
        std::max(res.max_tracking_angle_error_rad, out.angle_error_rad);
    if ((out.qdot_rad_s.cwiseAbs() - limit).maxCoeff() > 1e-12) res.any_limit_exceeded = true;
    robot.command_joint_velocity(out.qdot_rad_s);
    if (!robot.wait_for_next_cycle()) break;
    const JointVector& q = robot.q_true();
    if ((q - model.lower_rad).minCoeff() < -1e-12 || (model.upper_rad - q).minCoeff() < -1e-12)
      res.any_limit_exceeded = true;
    if (robot.time_s() >= traj.t_end_s()) {
      const Eigen::Isometry3d X = tool_pose(model, q);
      const bool ok =
          (X.translation() - res.X_WE_goal.translation()).norm() < req.position_tolerance_m &&
          rotation_angle_between(X.linear(), res.X_WE_goal.linear()) < req.angle_tolerance_rad;
      within = ok ? within + 1 : 0;
      if (within >= settle_cycles || robot.time_s() >= t_end) break;
    }
  }
  res.time_s = robot.time_s();
  res.q_final_rad = robot.q_true();
  res.X_WE_final = tool_pose(model, res.q_final_rad);
  res.final_position_error_m = (res.X_WE_final.translation() - res.X_WE_goal.translation()).norm();
  res.final_angle_error_rad =
      rotation_angle_between(res.X_WE_final.linear(), res.X_WE_goal.linear());
  res.reached = res.final_position_error_m < req.position_tolerance_m &&
                res.final_angle_error_rad < req.angle_tolerance_rad;
  if (!res.reached) {
    std::ostringstream m;
    m << "goal not reached after " << res.time_s << " s: position error "
      << res.final_position_error_m << " m (tolerance " << req.position_tolerance_m
      << "), angle error " << res.final_angle_error_rad << " rad (tolerance "
      << req.angle_tolerance_rad << ")";
    const auto count = [&res](ControlStatus st) { return res.status_counts[static_cast<int>(st)]; };
    if (count(ControlStatus::kJointLimit) > 0)
      m << "; a joint was held at its position limit for " << count(ControlStatus::kJointLimit)
        << " steps: the goal is likely outside the workspace";
    else if (count(ControlStatus::kSlowingNearSingularity) > 0)
      m << "; the arm was near a singularity for " << count(ControlStatus::kSlowingNearSingularity)
        << " steps: the goal is likely at the edge of the workspace";
    else if (count(ControlStatus::kSaturated) > 0)
      m << "; joint speeds saturated for " << count(ControlStatus::kSaturated)
        << " steps: the trajectory is too fast for the limits, try a longer duration";
    else if (count(ControlStatus::kFloor) > 0)
      m << "; the workspace floor stopped the tool";
    res.failure = m.str();
  }
  return res;
}

TrackSweepResult track_sweep(const ArmModel& model, const JointVector& q_start,
                             const TrackRequest& base, int n, unsigned seed,
                             const Eigen::Vector3d& centre, double half_width_m, double z_span_m) {
  if (n < 1 || n > 100000)
    throw InputError("sweep: expected 1..100000 goals, got " + std::to_string(n));
  TrackSweepResult out;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dxy(-half_width_m, half_width_m), dz(0.0, z_span_m),
      th(0.0, kPi);
  std::vector<double> ep, ea;
  for (int k = 0; k < n; ++k) {
    TrackRequest req = base;
    const double x = dxy(rng), y = dxy(rng), z = dz(rng), t = th(rng);
    req.goal.p_WG = centre + Eigen::Vector3d(x, y, k % 2 ? z : 0.0);
    req.goal.theta_rad = t;
    const TrackResult r = track_goal(model, q_start, req);
    ++out.goals;
    if (r.reached) {
      ++out.reached;
    } else {
      std::ostringstream m;
      m << "goal (" << req.goal.p_WG.transpose() << ", " << t << "): " << r.failure;
      out.failures.push_back(m.str());
    }
    ep.push_back(r.final_position_error_m);
    ea.push_back(r.final_angle_error_rad);
    out.worst_position_error_m = std::max(out.worst_position_error_m, r.final_position_error_m);
    out.worst_angle_error_rad = std::max(out.worst_angle_error_rad, r.final_angle_error_rad);
    out.max_joint_speed_ratio = std::max(out.max_joint_speed_ratio, r.max_joint_speed_ratio);
    out.max_tracking_position_error_m =
        std::max(out.max_tracking_position_error_m, r.max_tracking_position_error_m);
    out.max_tracking_angle_error_rad =
        std::max(out.max_tracking_angle_error_rad, r.max_tracking_angle_error_rad);
    for (int s = 0; s < kControlStatusCount; ++s) out.status_counts[s] += r.status_counts[s];
    out.any_non_finite_command |= r.any_non_finite_command;
    out.any_limit_exceeded |= r.any_limit_exceeded;
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  out.median_position_error_m = median(ep);
  out.median_angle_error_rad = median(ea);
  return out;
}

}  // namespace clearbag::control

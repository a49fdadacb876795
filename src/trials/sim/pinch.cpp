#include "clearbag/trials/pinch.hpp"

#include <chrono>
#include <cmath>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

namespace {

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_desired * R.transpose());
  return aa.angle() * aa.axis();
}

// E pose and 6 x 7 Jacobian (linear; angular) for the arm in a data that has run kinematics.
void tool_jacobian(const mjModel* m, mjData* d, int site, const int* arm_dof,
                   Eigen::Matrix<double, 6, kArmDof>& J) {
  std::vector<mjtNum> jp(3 * m->nv), jr(3 * m->nv);
  mj_jacSite(m, d, jp.data(), jr.data(), site);
  for (int i = 0; i < kArmDof; ++i)
    for (int r = 0; r < 3; ++r) {
      J(r, i) = jp[r * m->nv + arm_dof[i]];
      J(3 + r, i) = jr[r * m->nv + arm_dof[i]];
    }
}

Eigen::Isometry3d site_pose(const mjData* d, int site) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(d->site_xpos[3 * site], d->site_xpos[3 * site + 1],
                                    d->site_xpos[3 * site + 2]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = d->site_xmat[9 * site + 3 * r + c];
  return X;
}

Eigen::Matrix<double, kArmDof, 1> dls(const Eigen::Matrix<double, 6, kArmDof>& J,
                                      const Eigen::Matrix<double, 6, 1>& V, double lambda) {
  const Eigen::Matrix<double, 6, 6> A =
      J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
  return J.transpose() * A.ldlt().solve(V);
}

struct ArmIds {
  int qpos[kArmDof], dof[kArmDof], site;
};
ArmIds arm_ids(const World& w) {
  ArmIds ids{};
  const auto joints = w.robot().joints();
  for (int i = 0; i < kArmDof; ++i) {
    const int j = mj_name2id(w.model(), mjOBJ_JOINT, joints[i]->joint_name.c_str());
    ids.qpos[i] = w.model()->jnt_qposadr[j];
    ids.dof[i] = w.model()->jnt_dofadr[j];
  }
  ids.site = mj_name2id(w.model(), mjOBJ_SITE, "tool");
  return ids;
}

}  // namespace

std::string to_string(PinchSpot s) {
  switch (s) {
    case PinchSpot::kFlat:
      return "flat";
    case PinchSpot::kCrease:
      return "crease";
    case PinchSpot::kEdge:
      return "edge";
    case PinchSpot::kBall:
      return "ball";
  }
  return "?";
}

PinchSpot parse_pinch_spot(const std::string& s) {
  if (s == "flat") return PinchSpot::kFlat;
  if (s == "crease") return PinchSpot::kCrease;
  if (s == "edge") return PinchSpot::kEdge;
  if (s == "ball") return PinchSpot::kBall;
  throw ConfigError("spot: expected flat, crease, edge or ball, got '" + s + "'");
}

std::optional<GraspPose> choose_spot(const World& w, PinchSpot spot, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  constexpr double kGraspZ = -0.015;
  const auto& bag = w.bag_layout();
  const Eigen::Vector3d ball = w.ball_position_W();
  GraspPose g;
  if (spot == PinchSpot::kBall) {
    g.p_WG = ball;
    g.theta_rad = M_PI * U(rng);
  } else if (spot == PinchSpot::kCrease) {
    const auto c = w.highest_crease();
    if (!c) return std::nullopt;
    g.p_WG = c->first;
    g.theta_rad = wrap_half_turn(std::atan2(c->second.y(), c->second.x()));
  } else if (spot == PinchSpot::kEdge) {
    const auto ring = bag.border_ring();
    std::vector<int> sides;  // ring positions away from the corners
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const auto& n = bag.nodes[ring[k]];
      const bool corner_x = n.i <= 1 || n.i >= bag.nodes_x - 2;
      const bool corner_y = n.j <= 1 || n.j >= bag.nodes_y - 2;
      if (!(corner_x && corner_y)) sides.push_back(static_cast<int>(k));
    }
    const int k = sides[static_cast<int>(U(rng) * sides.size()) % sides.size()];
    const Eigen::Vector3d a = w.film_position_W(ring[(k + ring.size() - 1) % ring.size()]);
    const Eigen::Vector3d b = w.film_position_W(ring[(k + 1) % ring.size()]);
    g.p_WG = w.film_position_W(ring[k]);
    g.theta_rad = wrap_half_turn(std::atan2(b.y() - a.y(), b.x() - a.x()));
  } else {
    std::vector<Eigen::Vector3d> cands;
    for (std::size_t k = 0; k < bag.nodes.size(); ++k) {
      if (bag.nodes[k].layer != FilmLayer::kTop) continue;
      const Eigen::Vector3d p = w.film_position_W(static_cast<int>(k));
      if ((p - ball).head<2>().norm() < 0.045) continue;
      bool ok = w.classify_point(p) == SpotLabel::kFlat;
      // flat all around the pads (+-3 cm)
      for (double dx : {-0.012, 0.012})
        for (double dy : {-0.012, 0.012})
          ok = ok && w.classify_point(p + Eigen::Vector3d(dx, dy, 0)) == SpotLabel::kFlat;
      if (ok) cands.push_back(p);
    }
    if (cands.empty()) return std::nullopt;
    g.p_WG = cands[static_cast<int>(U(rng) * cands.size()) % cands.size()];
    g.theta_rad = M_PI * U(rng);
  }
  // A few millimetres of aiming error, as a planner would have.
  g.p_WG.x() += 0.004 * (U(rng) - 0.5);
  g.p_WG.y() += 0.004 * (U(rng) - 0.5);
  g.p_WG.z() = kGraspZ;
  return g;
}

std::optional<JointVector> solve_ik(const World& w, const Eigen::Isometry3d& X_WE_target,
                                    const JointVector& q_seed) {
  const mjModel* m = w.model();
  const World::ScratchData scratch = w.scratch_data();
  mjData* d = scratch.get();
  const ArmIds ids = arm_ids(w);
  const JointVector lo = w.robot().lower_limits(), hi = w.robot().upper_limits();
  JointVector q = q_seed;
  std::optional<JointVector> out;
  Eigen::Matrix<double, 6, kArmDof> J;
  for (int it = 0; it < 300; ++it) {
    for (int i = 0; i < kArmDof; ++i) d->qpos[ids.qpos[i]] = q[i];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    const Eigen::Isometry3d X = site_pose(d, ids.site);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = X_WE_target.translation() - X.translation();
    e.tail<3>() = rotation_error(X_WE_target.linear(), X.linear());
    if (e.head<3>().norm() < 5e-4 && e.tail<3>().norm() < 0.01) {
      out = q;
      break;
    }
    tool_jacobian(m, d, ids.site, ids.dof, J);
    JointVector dq = dls(J, e, 0.02);
    const double n = dq.norm();
    if (n > 0.3) dq *= 0.3 / n;
    q = (q + dq).cwiseMax(lo).cwiseMin(hi);
  }
  return out;
}

bool servo_tool_to(World& w, const Eigen::Isometry3d& X_WE_target, double duration_s,
                   const Eigen::Vector3d& v_ff_W, const Eigen::Vector3d& w_ff_W) {
  const ArmIds ids = arm_ids(w);
  const int steps = std::max(1, static_cast<int>(std::lround(0.005 / w.timestep_s())));
  const int cycles = static_cast<int>(std::lround(duration_s / (steps * w.timestep_s())));
  Eigen::Matrix<double, 6, kArmDof> J;
  for (int c = 0; c < cycles; ++c) {
    const Eigen::Isometry3d X = w.X_WE();
    Eigen::Matrix<double, 6, 1> V;
    V.head<3>() = v_ff_W + 10.0 * (X_WE_target.translation() - X.translation());
    V.tail<3>() = w_ff_W + 10.0 * rotation_error(X_WE_target.linear(), X.linear());
    tool_jacobian(w.model(), w.data(), ids.site, ids.dof, J);
    w.command_joint_velocity(dls(J, V, 0.01));
    if (!w.step(steps)) return false;
  }
  return true;
}

PinchResult run_scripted_pinch(World& w, const GraspPose& g, const PinchScript& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const double sim0 = w.time_s();
  PinchResult r;
  r.label = w.classify_point(g.p_WG);
  Eigen::Isometry3d X_grasp = Eigen::Isometry3d::Identity();
  {
    // With turn_before_carrying, the grasp's half turn as the trials' executor then picks it from
    // q_neutral (control::top_down_rotation_for_carry): the lift turns a quarter turn at most.
    const control::ArmModel model(w.robot());
    const JointVector& q0 = w.robot().q_neutral;
    X_grasp.linear() = s.turn_before_carrying ? control::top_down_rotation_for_carry(
                                                    g.theta_rad, s.lift_theta_rad,
                                                    control::tool_pose(model, q0).linear(), q0[6],
                                                    model.lower_rad[6], model.upper_rad[6])
                                              : R_WG_from_yaw(g.theta_rad);
  }
  X_grasp.translation() = g.p_WG;
  Eigen::Isometry3d X_pre = X_grasp;
  X_pre.translation().z() += s.approach_height_m;
  const auto q_pre = solve_ik(w, X_pre, w.robot().q_neutral);
  auto finish = [&](GraspOutcome o) {
    r.outcome = o;
    if (w.status().unstable) r.unstable_reason = w.status().reason;  // else keep "no IK solution"
    r.peak_speed = w.status().peak_speed;
    r.peak_speed_dof = w.status().peak_speed_dof;
    r.n_caught = w.capture().n_caught;
    r.n_slipped = w.capture().n_slipped;
    r.max_load_to_cap = w.capture().max_load_to_cap;
    r.slide_steps = w.capture().slide_steps;
    r.max_slide_m = w.capture().max_slide_m;
    r.lifted_fraction = w.film_heights(s.success_height_m).fraction_above_lift;
    r.ball_held = w.ball_between_pads();
    r.decided_after_s = w.capture().decided ? w.capture().decided_at_s - sim0 : -1.0;
    r.sim_s = w.time_s() - sim0;
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!q_pre) {
    r.unstable_reason = "no IK solution for the pre-grasp";
    return finish(GraspOutcome::kSlippedClosing);
  }
  w.set_arm_configuration(*q_pre);
  w.command_gripper({kGripper.max_opening_m, w.config().capture.grip_force_n});
  bool ok = servo_tool_to(w, X_pre, 0.1);
  // Descend along a straight line: fast, then slowly for the last touch_height (the soles meet
  // the film gently, as a careful robot would; a fast touch shot squeezed particles out).
  for (double z = s.approach_height_m; ok && z > 0;) {
    const double v = z > s.touch_height_m ? s.descend_speed_m_s : s.touch_speed_m_s;
    z = std::max(0.0, z - v * 0.02);
    Eigen::Isometry3d X = X_grasp;
    X.translation().z() += z;
    ok = servo_tool_to(w, X, 0.02, Eigen::Vector3d(0, 0, z > 0 ? -v : 0.0));
  }
  if (ok) ok = servo_tool_to(w, X_grasp, 0.3);  // settle at grasp height before closing
  // Close with the force limit.
  w.command_gripper({0.0, w.config().capture.grip_force_n});
  if (ok) ok = servo_tool_to(w, X_grasp, s.close_time_s);
  r.caught_at_close = w.capture().captured;
  r.ridge_height_m = w.capture().max_ridge_height_m;
  r.fold_height_m = w.capture().fold_height_m;
  r.zone_heights_m = w.capture().zone_heights_m;
  // Nothing caught and no ball between the pads: neither success nor ball_only can follow.
  auto decided = [&] {
    return s.stop_when_decided && !w.capture().captured && !w.ball_between_pads();
  };
  if (ok && decided()) return finish(classify_outcome(w, s.success_height_m));
  // Lift as the trials' executor does (control::GraspExecutor::start_move): a cubic from the
  // measured tool pose to the lift pose, the yaw turned to lift_theta within the wrist's range.
  const Eigen::Isometry3d X_close = w.X_WE();
  Eigen::Isometry3d X_top = Eigen::Isometry3d::Identity();
  X_top.translation() = s.lift_position_m;
  {
    const auto joints = w.robot().joints();
    const int j6 = mj_name2id(w.model(), mjOBJ_JOINT, joints[kArmDof - 1]->joint_name.c_str());
    const double q6 = w.data()->qpos[w.model()->jnt_qposadr[j6]];
    X_top.linear() = control::top_down_rotation_within_wrist_range(
        s.lift_theta_rad, X_close.linear(), q6, w.robot().lower_limits()[kArmDof - 1],
        w.robot().upper_limits()[kArmDof - 1]);
  }
  const double dist = (X_top.translation() - X_close.translation()).norm();
  const double angle = control::rotation_angle_between(X_close.linear(), X_top.linear());
  const double T = std::max({s.lift_duration_s, 1.5 * dist / s.max_linear_speed_m_s,
                             1.5 * angle / s.max_angular_speed_rad_s});
  const control::PoseTrajectory lift(X_close, X_top, 0.0, T);
  for (double t = 0; ok && t < T; t += 0.02) {
    const control::PoseSample p = lift.sample(std::min(T, t + 0.02));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = p.p_WE;
    X.linear() = p.R_WE;
    ok = servo_tool_to(w, X, 0.02, p.v_WE, p.w_WE);
    if (ok && decided()) return finish(classify_outcome(w, s.success_height_m));
  }
  for (double t = 0; ok && t < s.hold_time_s; t += 0.1) {
    ok = servo_tool_to(w, X_top, std::min(0.1, s.hold_time_s - t));
    if (ok && decided()) return finish(classify_outcome(w, s.success_height_m));
  }
  if (!ok) return finish(GraspOutcome::kUnstable);
  return finish(classify_outcome(w, s.success_height_m));
}

}  // namespace clearbag::sim

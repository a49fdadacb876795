// The capture model (modelled, not physics: docs/sim.md, "capture model"): which film the
// closing fingertip pads catch, the drag fold, and the Coulomb-limited anchors that hold it.
#include <algorithm>
#include <cmath>

#include "clearbag/sim/world.hpp"
#include "world_internal.hpp"

namespace clearbag::sim {

using detail::vec3;

double anchor_force_cap_n(const CaptureParams& cp, TipMaterial tips, bool bead,
                          double grip_force_n) {
  const double mu = tip_material_params(tips).friction;
  if (tips == TipMaterial::kRubber) return mu * grip_force_n;
  return mu * grip_force_n * (bead ? cp.tape_seal_force_share : cp.tape_fold_force_share);
}

void World::decide_capture() {
  // The catch (modelled): film standing at least h_min above the lying film, or the seal bead,
  // between the pad faces and within the pad area when the gap reaches capture_gap.
  const auto& cp = config_.capture;
  const auto& g = kGripper;
  const double r = config_.bag_params.particle_radius_m;
  const double zt = config_.table_z_m;
  // Centre height of top film lying on bottom film: on the bottom's spheres' tops.
  const double lying = 3 * r;
  capture_.decided = true;
  capture_.gap_at_capture_m = gripper_opening_m();
  capture_.decided_at_s = d_->time;
  const Eigen::Isometry3d X_HW = this->X_WH().inverse();
  const double z_E = robot_.X_HE.translation().z();
  std::vector<Anchor> caught;
  const auto is_caught = [&](int k) {
    return std::any_of(caught.begin(), caught.end(),
                       [&](const Anchor& a) { return a.particle == k; });
  };
  // Holds particle k where it is now, on finger `finger`'s pad area.
  const auto attach = [&](int k, int finger, bool bead) {
    Anchor a;
    a.particle = k;
    a.finger = finger;
    a.bead = bead;
    const int fb = finger_body_[finger];
    Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * fb);
    a.p_F = R.transpose() * (film_position_W(k) - vec3(d_->xpos + 3 * fb));
    a.p_F.x() = std::clamp(a.p_F.x(), -0.45 * g.pad_width_m, 0.45 * g.pad_width_m);
    a.p_F.z() = std::clamp(a.p_F.z(), -0.45 * g.pad_height_m, 0.45 * g.pad_height_m);
    a.force_cap_n = anchor_force_cap_n(cp, config_.tips, bead, gripper_force_n_);
    caught.push_back(a);
  };
  // Within the pad area (across the pad and along its height; z_H grows toward the table: film
  // just under the pad ends, squeezed by the soles, counts).
  const auto in_pad_area = [&](const Eigen::Vector3d& p_H) {
    return std::abs(p_H.x()) <= 0.5 * g.pad_width_m + r &&
           p_H.z() >= z_E - 0.5 * g.pad_height_m - r &&
           p_H.z() <= z_E + 0.5 * g.pad_height_m + 3 * r;
  };
  double ridge = 0;
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    const Eigen::Vector3d p_W = film_position_W(static_cast<int>(k));
    const Eigen::Vector3d p_H = X_HW * p_W;
    if (!in_pad_area(p_H)) continue;
    if (std::abs(p_H.y()) > 0.5 * capture_.gap_at_capture_m + 0.5 * g.pad_thickness_m) continue;
    const double h = p_W.z() - zt - lying;  // height above film lying on film
    const bool bead = bag_.nodes[k].layer == FilmLayer::kBorder;
    if (!bead) {
      ridge = std::max(ridge, h);
      capture_.zone_heights_m.push_back(h);
    }
    if (h < cp.h_min_m && !bead) continue;
    attach(static_cast<int>(k), p_H.y() >= 0 ? 0 : 1, bead);
  }
  capture_.max_ridge_height_m = ridge;
  // The drag fold: film dragged in from both sides stands between the faces.
  capture_.fold_height_m = capture_.pressed[0].empty() || capture_.pressed[1].empty()
                               ? 0.0
                               : 0.5 * (capture_.drag_m[0] + capture_.drag_m[1]);
  if (cp.drag_fold && capture_.fold_height_m >= cp.h_min_m) {
    for (int s = 0; s < 2; ++s)
      for (int k : capture_.pressed[s])
        if (!is_caught(k)) attach(k, s, false);
  }
  if (caught.empty()) return;
  // Friction is shared: two faces, each anchor carries its part of 2 mu N.
  for (auto& a : caught) {
    a.force_cap_n *= 2.0 / caught.size();
    a.p_F0 = a.p_F;
  }
  capture_.captured = true;
  capture_.n_caught = static_cast<int>(caught.size());
  capture_.anchors = std::move(caught);
}

void World::accumulate_drag() {
  // Drag fold bookkeeping (see CaptureParams::drag_fold): soles pressing film they can drag.
  const auto& bp = config_.bag_params;
  if (tip_material_params(config_.tips).friction <= bp.film_friction) return;  // it slides over
  const double dt = m_->opt.timestep;
  std::vector<int> pressed[2];
  for (int c = 0; c < d_->ncon; ++c) {
    const auto& con = d_->contact[c];
    for (int s = 0; s < 2; ++s) {
      int other = -1;
      if (con.geom1 == sole_geom_[s])
        other = con.geom2;
      else if (con.geom2 == sole_geom_[s])
        other = con.geom1;
      if (other < 0) continue;
      const int b = m_->geom_bodyid[other];
      const int k = b < static_cast<int>(film_of_body_.size()) ? film_of_body_[b] : -1;
      if (k < 0 || bag_.nodes[k].layer == FilmLayer::kBorder) continue;
      mjtNum f[6];
      mj_contactForce(m_, d_, c, f);
      if (f[0] > 0) pressed[s].push_back(k);
    }
  }
  for (int s = 0; s < 2; ++s) {
    if (pressed[s].empty()) continue;
    // The finger joint opens the gap: a closing finger has negative joint velocity.
    capture_.drag_m[s] += std::max(0.0, -d_->qvel[finger_dof_[s]]) * dt;
    capture_.pressed[s] = std::move(pressed[s]);
  }
}

void World::update_capture() {
  if (closing_ && !capture_.decided && config_.capture.drag_fold) accumulate_drag();
  if (closing_ && !capture_.decided && gripper_opening_m() <= config_.capture.capture_gap_m)
    decide_capture();
  for (int b : film_body_)
    for (int c = 0; c < 6; ++c) d_->xfrc_applied[6 * b + c] = 0;
  for (int s = 0; s < 2; ++s)
    for (int c = 0; c < 6; ++c) d_->xfrc_applied[6 * finger_body_[s] + c] = 0;
  if (!capture_.captured) return;
  const auto& cp = config_.capture;
  const auto& g = kGripper;
  std::vector<Anchor> kept;
  bool sliding = false;
  for (auto& a : capture_.anchors) {
    const int fb = finger_body_[a.finger];
    Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * fb);
    const Eigen::Vector3d o = vec3(d_->xpos + 3 * fb);
    Eigen::Vector3d a_W = o + R * a.p_F;
    mjtNum vel[6];
    mj_objectVelocity(m_, d_, mjOBJ_BODY, fb, vel, 0);
    const Eigen::Vector3d v_a = vec3(vel + 3) + vec3(vel).cross(a_W - o);
    const Eigen::Vector3d p = film_position_W(a.particle);
    const int dof = film_dof_[a.particle];
    const Eigen::Vector3d v_p(d_->qvel[dof], d_->qvel[dof + 1], d_->qvel[dof + 2]);
    Eigen::Vector3d F = cp.anchor_stiffness_n_m * (a_W - p) + cp.anchor_damping_n_s_m * (v_a - v_p);
    capture_.max_load_to_cap = std::max(capture_.max_load_to_cap, F.norm() / a.force_cap_n);
    if (F.norm() > a.force_cap_n) {
      sliding = true;
      // Coulomb slip: the film slides along the face; the anchor follows the particle.
      F *= a.force_cap_n / F.norm();
      const Eigen::Vector3d e = a_W - p;
      const double emax = a.force_cap_n / cp.anchor_stiffness_n_m;
      if (e.norm() > emax) a_W = p + e * (emax / e.norm());
      a.p_F = R.transpose() * (a_W - o);
      capture_.max_slide_m = std::max(capture_.max_slide_m, (a.p_F - a.p_F0).norm());
    }
    // Slid off the pad: released.
    if (std::abs(a.p_F.x()) > 0.5 * g.pad_width_m || std::abs(a.p_F.z()) > 0.5 * g.pad_height_m) {
      ++capture_.n_slipped;
      continue;
    }
    for (int c = 0; c < 3; ++c) d_->xfrc_applied[6 * film_body_[a.particle] + c] += F[c];
    const Eigen::Vector3d tq = (a_W - vec3(d_->xipos + 3 * fb)).cross(-F);
    for (int c = 0; c < 3; ++c) {
      d_->xfrc_applied[6 * fb + c] -= F[c];
      d_->xfrc_applied[6 * fb + 3 + c] += tq[c];
    }
    kept.push_back(a);
  }
  if (sliding) ++capture_.slide_steps;
  capture_.anchors = std::move(kept);
  if (capture_.anchors.empty()) capture_.captured = false;  // everything slipped out
}

}  // namespace clearbag::sim

// Ground truth of the simulated world: poses, film positions and heights, what lies under a
// point (ball, edge, crease, flat, off the bag), the highest crease, where the ball is.
#include "clearbag/sim/ground_truth.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "clearbag/sim/world.hpp"
#include "world_internal.hpp"

namespace clearbag::sim {

using detail::vec3;

namespace {

constexpr double kEdgeBandM = 0.012, kCreaseRadiusM = 0.015, kCreaseHeightM = 0.008;

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

// Whether p lies in the triangle (a, b, c) of the table plane (either winding; edges included).
bool point_in_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& p) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
  const bool neg = d1 < 0 || d2 < 0 || d3<0, pos = d1> 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

}  // namespace

double distance_to_closed_polyline(const std::vector<Eigen::Vector2d>& ring,
                                   const Eigen::Vector2d& p) {
  double best = 1e9;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& a = ring[i];
    const auto& b = ring[(i + 1) % ring.size()];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

std::string to_string(SpotLabel s) {
  switch (s) {
    case SpotLabel::kOffBag:
      return "off_bag";
    case SpotLabel::kFlat:
      return "flat";
    case SpotLabel::kCrease:
      return "crease";
    case SpotLabel::kEdge:
      return "edge";
    case SpotLabel::kBall:
      return "ball";
  }
  return "?";
}

JointState World::joint_state() const {
  JointState s;
  s.stamp_s = d_->time;
  for (int i = 0; i < kArmDof; ++i) {
    s.q_rad[i] = d_->qpos[arm_qpos_[i]];
    s.qdot_rad_s[i] = d_->qvel[arm_dof_[i]];
  }
  s.gripper_opening_m = gripper_opening_m();
  s.gripper_force_n =
      capture_.captured
          ? gripper_force_n_
          : 0.5 * (std::abs(d_->ctrl[finger_act_[0]]) + std::abs(d_->ctrl[finger_act_[1]]));
  return s;
}

Eigen::Isometry3d World::X_WE() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = vec3(d_->site_xpos + 3 * tool_site_);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = d_->site_xmat[9 * tool_site_ + 3 * r + c];
  return X;
}

Eigen::Isometry3d World::X_WH() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = vec3(d_->xpos + 3 * hand_body_);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = d_->xmat[9 * hand_body_ + 3 * r + c];
  return X;
}

Eigen::Vector3d World::ball_position_W() const { return vec3(d_->qpos + ball_qpos_); }

Eigen::Vector3d World::film_position_W(int k) const {
  const int b = film_body_[k];
  const int q = film_qpos_[k];
  return vec3(m_->body_pos + 3 * b) + vec3(d_->qpos + q);
}

std::vector<Eigen::Vector3d> World::film_positions_W() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(film_body_.size());
  for (std::size_t k = 0; k < film_body_.size(); ++k)
    out.push_back(film_position_W(static_cast<int>(k)));
  return out;
}

Eigen::Isometry3d World::X_WO() const {
  const auto ring = bag_.border_ring();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k : ring) c += film_position_W(k);
  c /= ring.size();
  // x axis: from the mean of the i = 0 column to the mean of the i = nx-1 column.
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  for (int j = 0; j < bag_.nodes_y; ++j) {
    a += film_position_W(bag_.index(0, j, FilmLayer::kBottom));
    b += film_position_W(bag_.index(bag_.nodes_x - 1, j, FilmLayer::kBottom));
  }
  const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(c.x(), c.y(), config_.table_z_m);
  return X;
}

FilmHeightStats World::film_heights(double lift_height_m) const {
  std::vector<double> h;
  for (const auto& p : film_positions_W()) h.push_back(p.z() - config_.table_z_m);
  std::sort(h.begin(), h.end());
  FilmHeightStats s;
  s.min_m = h.front();
  s.max_m = h.back();
  s.median_m = h[h.size() / 2];
  s.fraction_above_lift = static_cast<double>(std::count_if(
                              h.begin(), h.end(), [&](double v) { return v > lift_height_m; })) /
                          h.size();
  return s;
}

SpotLabel World::classify_point(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector2d p = p_W.head<2>();
  const Eigen::Vector3d ball = ball_position_W();
  if ((ball.head<2>() - p).norm() < config_.bag_params.ball_radius_m) return SpotLabel::kBall;
  std::vector<Eigen::Vector2d> ring;
  for (int k : bag_.border_ring()) ring.push_back(film_position_W(k).head<2>());
  const double d_edge = distance_to_closed_polyline(ring, p);
  if (d_edge < kEdgeBandM) return SpotLabel::kEdge;
  // Under film: inside the projection of some film triangle (not the border polygon, which
  // crosses itself where the seal is folded over and would call the doubly covered part outside).
  if (!on_bag(p_W)) return SpotLabel::kOffBag;
  const double r = config_.bag_params.particle_radius_m;
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    if (bag_.nodes[k].layer == FilmLayer::kBorder) continue;
    const Eigen::Vector3d q = film_position_W(static_cast<int>(k));
    if ((q.head<2>() - p).norm() < kCreaseRadiusM &&
        q.z() - config_.table_z_m - 3 * r > kCreaseHeightM &&
        (q.head<2>() - ball.head<2>()).norm() > 1.5 * config_.bag_params.ball_radius_m)
      return SpotLabel::kCrease;
  }
  return SpotLabel::kFlat;
}

bool World::on_bag(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector2d p = p_W.head<2>();
  for (FilmLayer layer : {FilmLayer::kBottom, FilmLayer::kTop}) {
    for (int j = 0; j + 1 < bag_.nodes_y; ++j) {
      for (int i = 0; i + 1 < bag_.nodes_x; ++i) {
        const Eigen::Vector2d a = film_position_W(bag_.index(i, j, layer)).head<2>();
        const Eigen::Vector2d b = film_position_W(bag_.index(i + 1, j, layer)).head<2>();
        const Eigen::Vector2d c = film_position_W(bag_.index(i + 1, j + 1, layer)).head<2>();
        const Eigen::Vector2d d = film_position_W(bag_.index(i, j + 1, layer)).head<2>();
        if (point_in_triangle(a, b, c, p) || point_in_triangle(a, c, d, p)) return true;
      }
    }
  }
  return false;
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> World::highest_crease() const {
  const double r = config_.bag_params.particle_radius_m;
  const Eigen::Vector3d ball = ball_position_W();
  std::vector<Eigen::Vector2d> ring;
  for (int k : bag_.border_ring()) ring.push_back(film_position_W(k).head<2>());
  int best = -1;
  double hbest = kCreaseHeightM;
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    if (bag_.nodes[k].layer != FilmLayer::kTop) continue;
    const Eigen::Vector3d q = film_position_W(static_cast<int>(k));
    const double h = q.z() - config_.table_z_m - 3 * r;
    if ((q.head<2>() - ball.head<2>()).norm() < 2.2 * config_.bag_params.ball_radius_m) continue;
    if (distance_to_closed_polyline(ring, q.head<2>()) < 0.025) continue;
    if (h > hbest) hbest = h, best = static_cast<int>(k);
  }
  if (best < 0) return std::nullopt;
  const Eigen::Vector3d top = film_position_W(best);
  // Ridge direction: principal axis of the raised particles near the top.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    const Eigen::Vector3d q = film_position_W(static_cast<int>(k));
    if ((q.head<2>() - top.head<2>()).norm() < 0.045 &&
        q.z() - config_.table_z_m - 3 * r > 0.5 * hbest)
      pts.push_back(q.head<2>());
  }
  for (const auto& q : pts) mean += q;
  mean /= pts.size();
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& q : pts) C += (q - mean) * (q - mean).transpose();
  Eigen::Vector2d dir(1, 0);
  if (pts.size() >= 2) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    dir = es.eigenvectors().col(1);
  }
  return std::make_pair(top, Eigen::Vector3d(dir.x(), dir.y(), 0).normalized());
}

bool World::ball_inside_bag() const {
  const Eigen::Vector3d ball = ball_position_W();
  std::vector<Eigen::Vector2d> ring;
  for (int k : bag_.border_ring()) ring.push_back(film_position_W(k).head<2>());
  if (!point_in_polygon(ring, ball.head<2>())) return false;
  // Some top-layer particle near the ball is higher than the ball's centre (the film covers it).
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    if (bag_.nodes[k].layer != FilmLayer::kTop) continue;
    const Eigen::Vector3d q = film_position_W(static_cast<int>(k));
    if ((q.head<2>() - ball.head<2>()).norm() < 1.2 * config_.bag_params.ball_radius_m &&
        q.z() > ball.z())
      return true;
  }
  return false;
}

bool World::ball_between_pads() const {
  bool touch[2] = {false, false};
  for (int c = 0; c < d_->ncon; ++c) {
    const auto& con = d_->contact[c];
    for (int s = 0; s < 2; ++s)
      if ((con.geom1 == pad_geom_[s] && con.geom2 == ball_geom_) ||
          (con.geom2 == pad_geom_[s] && con.geom1 == ball_geom_))
        touch[s] = true;
  }
  return touch[0] && touch[1];
}

}  // namespace clearbag::sim

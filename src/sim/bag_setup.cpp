// Making the seed's settled bag state (World::prepare): the bag placed, the ball inserted, the
// bag crumpled if asked, settled; and the on-disk cache of such states.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/world.hpp"
#include "world_internal.hpp"

namespace clearbag::sim {

using detail::vec3;

namespace {

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

}  // namespace

void World::set_particle_W(int k, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q = p_W - vec3(m_->body_pos + 3 * film_body_[k]);
  for (int c = 0; c < 3; ++c) {
    d_->qpos[film_qpos_[k] + c] = q[c];
    d_->qvel[film_dof_[k] + c] = 0;
  }
}

void World::place_bag(std::mt19937_64& rng) {
  const auto& bp = config_.bag_params;
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Eigen::Vector2d c(kBagCentreX + bp.mean_center_dx_m + bp.max_center_offset_m * U(rng),
                          kBagCentreY + bp.max_center_offset_m * U(rng));
  // Zip strip (the bag's +y edge) toward -x_W (image left, yaw +pi/2) or +x_W (image right).
  std::normal_distribution<double> N(0.0, 1.0);
  const double yaw = (U(rng) < 0 ? 0.5 : -0.5) * M_PI + bp.zip_yaw_sd_rad * N(rng);
  const Eigen::Rotation2Dd R(yaw);
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    const auto& n = bag_.nodes[k];
    const Eigen::Vector2d p = c + R * Eigen::Vector2d(n.x_m, n.y_m);
    set_particle_W(static_cast<int>(k), {p.x(), p.y(), config_.table_z_m + n.z0_m});
  }
  const double fx = bp.ball_offset_fraction * 0.5 * bp.size_x_m;
  const double fy = bp.ball_offset_fraction * 0.5 * bp.size_y_m;
  ball_O_ = Eigen::Vector2d(fx * U(rng), fy * U(rng));
  const Eigen::Vector2d b = c + R * ball_O_;
  mjtNum* q = d_->qpos + ball_qpos_;
  q[0] = b.x();
  q[1] = b.y();
  q[2] = config_.table_z_m + 2 * bp.particle_radius_m + bp.ball_radius_m;
  q[3] = 1, q[4] = q[5] = q[6] = 0;
  for (int i = 0; i < 6; ++i) d_->qvel[ball_dof_ + i] = 0;
  mj_forward(m_, d_);
}

void World::insert_ball() {
  // The top layer starts above the ball; links from the border up to it are too long. Tighten
  // them to the film's length while the layer drapes over the ball. The top film's length is that
  // of a tent over the ball (flat film elsewhere, plus top_slack): film drawn over the ball by
  // whoever filled the bag. A uniformly longer top layer lies flat under compression and pushes
  // the seal up instead.
  const auto& bp = config_.bag_params;
  const double R = bp.ball_radius_m, r = bp.particle_radius_m;
  auto tent = [&](const BagLayout::Node& nd) {
    if (nd.layer != FilmLayer::kTop) return 0.0;
    const double rho = (Eigen::Vector2d(nd.x_m, nd.y_m) - ball_O_).norm();
    const double r0 = 0.5 * R, r1 = R + 0.04;
    const double H = 2 * R + r;
    if (rho <= r0) return H;
    if (rho >= r1) return 0.0;
    const double c = std::cos(0.5 * M_PI * (rho - r0) / (r1 - r0));
    return H * c * c;
  };
  struct Tight {
    int eq = -1, tendon = -1;
    double l0 = 0, rest = 0;
  };
  std::vector<Tight> tight;
  std::vector<int> eq_of_tendon(m_->ntendon, -1);
  for (int e = 0; e < m_->neq; ++e)
    if (m_->eq_type[e] == mjEQ_TENDON) eq_of_tendon[m_->eq_obj1id[e]] = e;
  for (int t = 0; t < m_->ntendon; ++t) {
    const int adr = m_->tendon_adr[t];
    const int sa = m_->wrap_objid[adr], sb = m_->wrap_objid[adr + 1];
    const int ka = std::stoi(std::string(mj_id2name(m_, mjOBJ_SITE, sa)).substr(3));
    const int kb = std::stoi(std::string(mj_id2name(m_, mjOBJ_SITE, sb)).substr(3));
    const auto& na = bag_.nodes[ka];
    const auto& nb = bag_.nodes[kb];
    const bool top = (na.layer == FilmLayer::kTop || nb.layer == FilmLayer::kTop);
    const double rest = std::sqrt(std::pow(na.x_m - nb.x_m, 2) + std::pow(na.y_m - nb.y_m, 2) +
                                  std::pow(tent(na) - tent(nb), 2)) *
                        (top ? 1.0 + bp.top_slack : 1.0);
    const double l0 = m_->tendon_length0[t];
    if (std::abs(l0 - rest) > 1e-4 * rest) tight.push_back({eq_of_tendon[t], t, l0, rest});
  }
  const double T = 0.4;
  const int n = static_cast<int>(T / m_->opt.timestep);
  for (int s = 0; s <= n && !status_.unstable; ++s) {
    const double a = smoothstep(static_cast<double>(s) / n);
    for (const auto& t : tight) {
      const double L = (1 - a) * t.l0 + a * t.rest;
      if (t.eq >= 0) m_->eq_data[mjNEQDATA * t.eq] = L - t.l0;
      if (m_->tendon_limited[t.tendon])
        m_->tendon_range[2 * t.tendon + 1] = std::max(L, m_->tendon_range[2 * t.tendon]);
    }
    step(1);
  }
}

void World::crumple(std::mt19937_64& rng) {
  const auto& bp = config_.bag_params;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto ring = bag_.border_ring();
  for (int push = 0; push < bp.crumple_pushes && !status_.unstable; ++push) {
    const int ia = static_cast<int>(U(rng) * ring.size()) % ring.size();
    const int a = ring[ia];
    int b = a;
    double far = -1;
    for (int k : ring) {
      const double dd = (film_position_W(k) - film_position_W(a)).head<2>().norm();
      if (dd > far) far = dd, b = k;
    }
    const double ratio =
        bp.crumple_ratio_min + (bp.crumple_ratio_max - bp.crumple_ratio_min) * U(rng);
    const double lift = 0.01 + 0.02 * U(rng);
    const Eigen::Vector3d pa0 = film_position_W(a), pb0 = film_position_W(b);
    const int ks[2] = {a, b};
    const Eigen::Vector3d p0[2] = {pa0, pb0};
    const Eigen::Vector3d goal[2] = {pa0 + 0.5 * ratio * (pb0 - pa0),
                                     pb0 + 0.5 * ratio * (pa0 - pb0)};
    for (int h = 0; h < 2; ++h) {
      const int e = grab_eq_[h];
      m_->eq_obj2id[e] = film_body_[ks[h]];
      for (int c = 0; c < 6; ++c) m_->eq_data[mjNEQDATA * e + c] = 0;
      for (int c = 0; c < 3; ++c) d_->mocap_pos[3 * pusher_mocap_[h] + c] = p0[h][c];
      m_->eq_active[e] = 1;
    }
    const double T = 0.6;
    const int n = static_cast<int>(T / m_->opt.timestep);
    for (int s = 0; s <= n && !status_.unstable; ++s) {
      const double u = static_cast<double>(s) / n;
      const double a_s = smoothstep(u);
      for (int h = 0; h < 2; ++h) {
        Eigen::Vector3d p = p0[h] + a_s * (goal[h] - p0[h]);
        p.z() += lift * std::sin(M_PI * u);
        for (int c = 0; c < 3; ++c) d_->mocap_pos[3 * pusher_mocap_[h] + c] = p[c];
      }
      step(1);
    }
    for (int h = 0; h < 2; ++h) m_->eq_active[grab_eq_[h]] = 0;
    settle(0.4, 0.01);
  }
}

bool World::settle(double max_s, double tol) {
  const int n = static_cast<int>(max_s / m_->opt.timestep);
  int calm = 0;
  for (int s = 0; s < n; ++s) {
    if (!step(1)) return false;
    double vmax = 0;
    for (int dof : film_dof_)
      for (int c = 0; c < 3; ++c) vmax = std::max(vmax, std::abs(d_->qvel[dof + c]));
    for (int c = 0; c < 3; ++c) vmax = std::max(vmax, std::abs(d_->qvel[ball_dof_ + c]));
    calm = vmax < tol ? calm + 1 : 0;
    if (calm >= 50) return true;
  }
  return true;
}

// Bump when the recipe that makes a settled state changes (place_bag, insert_ball, settle,
// crumple) without changing the model: cached states of the old recipe are then not reused.
constexpr int kStateRecipeVersion = 3;
// CG tolerance while a bag state is made (the MJCF's; SimConfig::solver_tolerance is the
// episode's).
constexpr double kSettleSolverTolerance = 1e-8;

std::string World::cache_key() const {
  std::ostringstream os;
  os << build_world_mjcf(config_, robot_) << "|" << config_.seed << "|" << to_string(config_.bag)
     << "|recipe " << kStateRecipeVersion;
  const std::size_t h = std::hash<std::string>{}(os.str());
  std::ostringstream name;
  name << "bag_" << to_string(config_.bag) << "_s" << config_.seed << "_" << std::hex << h
       << ".state";
  return name.str();
}

bool World::prepare(const std::string& cache_dir) {
  namespace fs = std::filesystem;
  std::string path;
  if (!cache_dir.empty()) {
    path = (fs::path(cache_dir) / cache_key()).string();
    if (fs::exists(path)) {
      try {
        restore_state(SimState::load(path));
        use_episode_numerics();
        prepare_wall_s_ = 0;
        return !status_.unstable;
      } catch (const InputError&) {
        // A state file from an older format or another model: make the state again.
      }
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  // States never depend on the episode's numerics (SimConfig::solver_tolerance, episode_*): they
  // settle with the MJCF's step and iterations and MuJoCo's default tolerance.
  m_->opt.timestep = config_.timestep_s;
  m_->opt.iterations = config_.solver_iterations;
  m_->opt.tolerance = kSettleSolverTolerance;
  std::mt19937_64 rng(config_.seed * 0x9E3779B97F4A7C15ull + 12345);
  place_bag(rng);
  insert_ball();
  settle(0.6, 0.005);
  if (config_.bag == BagState::kCrumpled) crumple(rng);
  settle(1.0, 0.005);
  // Sim time restarts at 0 for the episode; the commands are at rest.
  d_->time = 0;
  capture_ = CaptureState{};
  use_episode_numerics();
  prepare_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (status_.unstable) return false;
  // From here a fresh state and one loaded from the cache are the same bits (warm start included).
  restore_state(save_state());
  if (!path.empty()) {
    fs::create_directories(cache_dir);
    save_state().save(path);
  }
  return true;
}

}  // namespace clearbag::sim

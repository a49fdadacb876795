#include "clearbag/sim/world.hpp"

#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/mujoco_errors.hpp"

namespace clearbag::sim {

namespace {

constexpr double kArmKv[kArmDof] = {150, 150, 80, 80, 20, 20, 20};  // velocity servo gains [N m s/rad]
constexpr double kFingerKp = 2000.0;  // [N/m]
constexpr double kFingerKd = 20.0;    // [N s/m]
constexpr double kFingerSpeed = 0.1;  // opening speed [m/s]
constexpr double kPaperGraspZ = -0.015;
constexpr double kEdgeBandM = 0.012, kCreaseRadiusM = 0.015, kCreaseHeightM = 0.008;

int require_id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("clearbag sim model: missing element '" + name + "'");
  return id;
}

Eigen::Vector3d vec3(const mjtNum* p) { return {p[0], p[1], p[2]}; }

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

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
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
  const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

const char* warning_name(int i) {
  switch (i) {
    case mjWARN_INERTIA: return "INERTIA";
    case mjWARN_CONTACTFULL: return "CONTACTFULL";
    case mjWARN_CNSTRFULL: return "CNSTRFULL";
    case mjWARN_VGEOMFULL: return "VGEOMFULL";
    case mjWARN_BADQPOS: return "BADQPOS";
    case mjWARN_BADQVEL: return "BADQVEL";
    case mjWARN_BADQACC: return "BADQACC";
    case mjWARN_BADCTRL: return "BADCTRL";
    default: return "OTHER";
  }
}

// Compiling the MJCF takes a second or two; worlds with the same text share one compiled model
// (each World edits its own copy).
mjModel* compiled_model_copy(const std::string& xml) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<mjModel, void (*)(mjModel*)>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(xml);
  if (it == cache.end()) {
    char err[1000] = "";
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    if (mj_makeEmptyFileVFS(&vfs, "world.xml", static_cast<int>(xml.size())) != 0)
      throw std::runtime_error("clearbag sim: could not allocate the model's virtual file");
    const int f = mj_findFileVFS(&vfs, "world.xml");
    std::memcpy(vfs.filedata[f], xml.data(), xml.size());
    mjModel* m = mj_loadXML("world.xml", &vfs, err, sizeof(err));
    mj_deleteVFS(&vfs);
    if (!m) throw std::runtime_error(std::string("clearbag sim: MuJoCo rejected the world model: ") + err);
    if (cache.size() > 8) cache.clear();
    it = cache.emplace(xml, std::unique_ptr<mjModel, void (*)(mjModel*)>(m, mj_deleteModel)).first;
  }
  return mj_copyModel(nullptr, it->second.get());
}

// Spare mjData by model (the MJCF's hash): mj_makeData of this world's data (a ~250 MB buffer
// for njmax 4000, nconmax 1500) costs ~1.5 s, mostly the first touch of its pages; mj_resetData
// on a spare (what mj_makeData itself ends with) gives the same fresh data in ~20 ms. Shared by
// all threads; at most kMaxSpares kept (a sweep worker holds two at a time: its World's and
// solve_ik's scratch).
class DataPool {
 public:
  static DataPool& instance() {
    static DataPool pool;
    return pool;
  }
  mjData* take(std::size_t key, const mjModel* m) {
    mjData* d = nullptr;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto it = spares_.begin(); it != spares_.end(); ++it)
        if (it->first == key) {
          d = it->second;
          spares_.erase(it);
          break;
        }
    }
    if (!d) return mj_makeData(m);
    mj_resetData(m, d);
    return d;
  }
  void give(std::size_t key, mjData* d) {
    if (!d) return;
    std::lock_guard<std::mutex> lock(mu_);
    spares_.emplace_back(key, d);
    if (spares_.size() > kMaxSpares) {
      mj_deleteData(spares_.front().second);
      spares_.erase(spares_.begin());
    }
  }
  ~DataPool() {
    for (auto& [key, d] : spares_) mj_deleteData(d);
  }

 private:
  static constexpr std::size_t kMaxSpares = 4;
  std::mutex mu_;
  std::vector<std::pair<std::size_t, mjData*>> spares_;
};

}  // namespace

double distance_to_closed_polyline(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p) {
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
    case SpotLabel::kOffBag: return "off_bag";
    case SpotLabel::kFlat: return "flat";
    case SpotLabel::kCrease: return "crease";
    case SpotLabel::kEdge: return "edge";
    case SpotLabel::kBall: return "ball";
  }
  return "?";
}

World::World(const SimConfig& config)
    : config_(config), robot_(control::sawyer_description()), bag_(make_bag_layout(config.bag_params)) {
  install_mujoco_handlers();
  config_.validate();
  const std::string xml = build_world_mjcf(config_, robot_);
  m_ = compiled_model_copy(xml);
  data_key_ = std::hash<std::string>{}(xml);
  d_ = DataPool::instance().take(data_key_, m_);
  if (!d_) throw std::runtime_error("clearbag sim: mj_makeData failed");
  const auto joints = robot_.joints();
  for (int i = 0; i < kArmDof; ++i) {
    const int j = require_id(m_, mjOBJ_JOINT, joints[i]->joint_name);
    arm_qpos_[i] = m_->jnt_qposadr[j];
    arm_dof_[i] = m_->jnt_dofadr[j];
    arm_act_[i] = require_id(m_, mjOBJ_ACTUATOR, joints[i]->joint_name);
  }
  const char* fingers[2] = {"finger_l", "finger_r"};
  for (int s = 0; s < 2; ++s) {
    const int j = require_id(m_, mjOBJ_JOINT, fingers[s]);
    finger_qpos_[s] = m_->jnt_qposadr[j];
    finger_dof_[s] = m_->jnt_dofadr[j];
    finger_act_[s] = require_id(m_, mjOBJ_ACTUATOR, fingers[s]);
    finger_body_[s] = require_id(m_, mjOBJ_BODY, fingers[s]);
    pad_geom_[s] = require_id(m_, mjOBJ_GEOM, s == 0 ? "pad_l" : "pad_r");
    sole_geom_[s] = require_id(m_, mjOBJ_GEOM, s == 0 ? "sole_l" : "sole_r");
  }
  tool_site_ = require_id(m_, mjOBJ_SITE, "tool");
  hand_body_ = require_id(m_, mjOBJ_BODY, "right_hand");
  ball_body_ = require_id(m_, mjOBJ_BODY, "ball");
  ball_geom_ = require_id(m_, mjOBJ_GEOM, "ball");
  const int bj = require_id(m_, mjOBJ_JOINT, "ball_free");
  ball_qpos_ = m_->jnt_qposadr[bj];
  ball_dof_ = m_->jnt_dofadr[bj];
  for (std::size_t k = 0; k < bag_.nodes.size(); ++k) {
    const int b = require_id(m_, mjOBJ_BODY, "film_" + std::to_string(k));
    film_body_.push_back(b);
    if (static_cast<int>(film_of_body_.size()) <= b) film_of_body_.resize(b + 1, -1);
    film_of_body_[b] = static_cast<int>(k);
    if (config_.tile_bodies) {  // the particle's tile (and ball sphere), in bodies of their own
      std::vector<std::string> names = {"tile_" + std::to_string(k)};
      if (config_.bag_params.has_ball_contact_spheres())
        names.push_back("ballcontact_" + std::to_string(k));
      for (const auto& name : names) {
        const int tb = require_id(m_, mjOBJ_BODY, name);
        if (static_cast<int>(film_of_body_.size()) <= tb) film_of_body_.resize(tb + 1, -1);
        film_of_body_[tb] = static_cast<int>(k);
      }
    }
    const int j = m_->body_jntadr[b];
    film_qpos_.push_back(m_->jnt_qposadr[j]);
    film_dof_.push_back(m_->jnt_dofadr[j]);
    for (int c = 0; c < 3; ++c) film_dof_damping_.push_back(m_->dof_damping[m_->jnt_dofadr[j] + c]);
  }
  for (int h = 0; h < 2; ++h) {
    grab_eq_[h] = require_id(m_, mjOBJ_EQUALITY, "grab_" + std::to_string(h));
    pusher_mocap_[h] = m_->body_mocapid[require_id(m_, mjOBJ_BODY, "pusher_" + std::to_string(h))];
  }
  gripper_force_n_ = config_.capture.grip_force_n;
  use_episode_numerics();
  set_arm_configuration(robot_.q_neutral);
  d_->qpos[finger_qpos_[0]] = d_->qpos[finger_qpos_[1]] = 0.5 * kGripper.max_opening_m;
  mj_forward(m_, d_);
}

void World::use_episode_numerics() {
  m_->opt.timestep = config_.episode_timestep_s > 0 ? config_.episode_timestep_s : config_.timestep_s;
  m_->opt.iterations =
      config_.episode_solver_iterations > 0 ? config_.episode_solver_iterations : config_.solver_iterations;
  m_->opt.tolerance = config_.solver_tolerance;
  scale_film_damping(config_.episode_film_damping_scale);
  status_.peak_speed = 0;  // the episode's peak, not the settling's
  status_.peak_speed_dof = -1;
}

void World::begin_lift(double duration_s) {
  if (config_.lift_drag_reference_s > 0 && std::isfinite(duration_s) && duration_s > 0)
    scale_film_damping(config_.episode_film_damping_scale * duration_s / config_.lift_drag_reference_s);
}

void World::end_lift() {
  scale_film_damping(config_.episode_film_damping_scale);
  following_lift_ = false;
}

void World::follow_lift(bool lifting, double duration_s) {
  if (lifting && !following_lift_) begin_lift(duration_s);
  if (!lifting && following_lift_) end_lift();
  following_lift_ = lifting;
}

void World::scale_film_damping(double scale) {
  film_damping_scale_ = scale;
  for (std::size_t k = 0; k < film_dof_.size(); ++k)
    for (int c = 0; c < 3; ++c) m_->dof_damping[film_dof_[k] + c] = scale * film_dof_damping_[3 * k + c];
}

World::ScratchData World::scratch_data() const {
  const std::size_t key = data_key_;
  mjData* d = DataPool::instance().take(key, m_);
  if (!d) throw std::runtime_error("clearbag sim: mj_makeData failed");
  return ScratchData(d, [key](mjData* p) { DataPool::instance().give(key, p); });
}

World::~World() {
  set_step_profiling(false);
  DataPool::instance().give(data_key_, d_);
  if (m_) mj_deleteModel(m_);
}

void World::set_arm_configuration(const JointVector& q) {
  for (int i = 0; i < kArmDof; ++i) {
    d_->qpos[arm_qpos_[i]] = q[i];
    d_->qvel[arm_dof_[i]] = 0.0;
  }
  qdot_cmd_.setZero();
  mj_forward(m_, d_);
}

void World::command_joint_velocity(const JointVector& qdot) {
  const JointVector vmax = robot_.velocity_limits();
  const JointVector lo = robot_.lower_limits(), hi = robot_.upper_limits();
  for (int i = 0; i < kArmDof; ++i) {
    double v = std::isfinite(qdot[i]) ? std::clamp(qdot[i], -vmax[i], vmax[i]) : 0.0;
    const double q = d_->qpos[arm_qpos_[i]];
    if ((q >= hi[i] && v > 0) || (q <= lo[i] && v < 0)) v = 0.0;
    qdot_cmd_[i] = v;
  }
}

void World::command_gripper(const GripperCommand& c) {
  const double open = std::isfinite(c.opening_m) ? std::clamp(c.opening_m, 0.0, kGripper.max_opening_m)
                                                 : gripper_cmd_m_;
  if (std::isfinite(c.max_force_n) && c.max_force_n > 0) gripper_force_n_ = std::min(c.max_force_n, 40.0);
  if (open > gripper_opening_m() + 0.001) {
    // Opening releases whatever was caught.
    capture_ = CaptureState{};
    closing_ = false;
  } else if (open < gripper_opening_m() - 0.001) {
    if (!closing_) capture_ = CaptureState{};
    closing_ = true;
  }
  gripper_cmd_m_ = open;
}

double World::gripper_opening_m() const {
  return d_->qpos[finger_qpos_[0]] + d_->qpos[finger_qpos_[1]];
}

void World::apply_controls() {
  // Arm: velocity servo with gravity and Coriolis compensation (the Sawyer compensates gravity).
  for (int i = 0; i < kArmDof; ++i) {
    const double tau = d_->qfrc_bias[arm_dof_[i]] + kArmKv[i] * (qdot_cmd_[i] - d_->qvel[arm_dof_[i]]);
    const double lim = m_->actuator_ctrlrange[2 * arm_act_[i] + 1];
    d_->ctrl[arm_act_[i]] = std::clamp(tau, -lim, lim);
  }
  // Gripper: the target opening moves at a limited speed; a PD servo with a force limit follows.
  const double dt = m_->opt.timestep;
  if (capture_.captured) {
    gripper_target_m_ = capture_.gap_at_capture_m;  // the caught film holds the faces apart
  } else {
    const double step = kFingerSpeed * dt;
    gripper_target_m_ += std::clamp(gripper_cmd_m_ - gripper_target_m_, -step, step);
  }
  for (int s = 0; s < 2; ++s) {
    const double e = 0.5 * gripper_target_m_ - d_->qpos[finger_qpos_[s]];
    const double f = kFingerKp * e - kFingerKd * d_->qvel[finger_dof_[s]];
    d_->ctrl[finger_act_[s]] = std::clamp(f, -gripper_force_n_, gripper_force_n_);
  }
}

void World::decide_capture() {
  // The catch (modelled): film standing at least h_min above the lying film, or the seal bead,
  // between the pad faces and within the pad area when the gap reaches capture_gap.
  const auto& cp = config_.capture;
  const auto& g = kGripper;
  const double r = config_.bag_params.particle_radius_m;
  const double zt = config_.table_z_m;
  // Centre height of top film lying on bottom film: on the bottom's tiles, or (top film not
  // resting on tiles) on its spheres' tops.
  const auto& bp = config_.bag_params;
  const double lying = bp.top_rests_on_tiles ? 2 * r + bp.tile_half_thickness_m : 3 * r;
  capture_.decided = true;
  capture_.gap_at_capture_m = gripper_opening_m();
  capture_.decided_at_s = d_->time;
  const Eigen::Isometry3d X_HW = this->X_WH().inverse();
  const double z_E = robot_.X_HE.translation().z();
  const double tip = tip_material_params(config_.tips).friction;
  const double share = config_.tips == TipMaterial::kRubber ? 1.0 : cp.tape_fold_force_share;
  std::vector<Anchor> caught;
  const auto is_caught = [&](int k) {
    return std::any_of(caught.begin(), caught.end(), [&](const Anchor& a) { return a.particle == k; });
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
    a.force_cap_n = tip * gripper_force_n_ * (bead ? 1.0 : share);
    caught.push_back(a);
  };
  // Within the pad area (across the pad and along its height; z_H grows toward the table: film
  // just under the pad ends, squeezed by the soles, counts).
  const auto in_pad_area = [&](const Eigen::Vector3d& p_H) {
    return std::abs(p_H.x()) <= 0.5 * g.pad_width_m + r && p_H.z() >= z_E - 0.5 * g.pad_height_m - r &&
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
      if (con.geom1 == sole_geom_[s]) other = con.geom2;
      else if (con.geom2 == sole_geom_[s]) other = con.geom1;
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

void World::set_unstable(std::string reason) {
  status_.unstable = true;
  status_.reason = std::move(reason);
}

bool World::check_stability() {
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d_->warning[i].number > 0) {
      std::ostringstream os;
      os << "seed " << config_.seed << ": MuJoCo warning " << warning_name(i) << " at t=" << d_->time
         << " s";
      set_unstable(os.str());
      return false;
    }
  }
  // A runaway grows; a contact's kick decays. A film particle squeezed between a tape pad and the
  // table, or whipped in the lift, is shot out at up to 5.5 m/s for one step and is back under 2 m/s
  // within three (docs/design/runaway_rule.md). So speed over the cap is a runaway when
  // some DoF stays over it for max_speed_steps steps in a row, or passes twice the cap at once.
  int fastest = -1;
  for (int i = 0; i < m_->nv; ++i) {
    // The ball's spin may be fast (it rolls: 5 rad/s at 0.1 m/s); cap it 20x higher.
    const bool spin = i >= ball_dof_ + 3 && i < ball_dof_ + 6;
    const double cap = spin ? 20 * config_.max_speed_m_s : config_.max_speed_m_s;
    const double v = std::abs(d_->qvel[i]);
    if (!spin && v > status_.peak_speed) {
      status_.peak_speed = v;
      status_.peak_speed_dof = i;
    }
    if (!std::isfinite(d_->qvel[i]) || v > 2 * cap) {
      std::ostringstream os;
      os << "seed " << config_.seed << ": runaway or NaN velocity " << d_->qvel[i] << " at dof " << i
         << ", t=" << d_->time << " s";
      set_unstable(os.str());
      return false;
    }
    if (v > cap && (fastest < 0 || v > std::abs(d_->qvel[fastest]))) fastest = i;
  }
  status_.fast_steps = fastest >= 0 ? status_.fast_steps + 1 : 0;
  if (status_.fast_steps >= config_.max_speed_steps) {
    std::ostringstream os;
    os << "seed " << config_.seed << ": runaway or NaN velocity " << d_->qvel[fastest] << " at dof " << fastest
       << ", t=" << d_->time << " s (over the cap " << status_.fast_steps << " steps in a row)";
    set_unstable(os.str());
    return false;
  }
  // The ball never leaves the bag (it is sealed): a ball farther than two particle pitches from
  // every film particle has passed between them (the film has no geometry between its
  // particles), which is a failure of the model, not an outcome.
  const Eigen::Vector3d ball = ball_position_W();
  const double reach = config_.bag_params.ball_radius_m + 2.0 * std::max(bag_.pitch_x_m, bag_.pitch_y_m);
  bool near_film = false;
  for (std::size_t k = 0; k < bag_.nodes.size() && !near_film; ++k)
    near_film = (film_position_W(static_cast<int>(k)) - ball).squaredNorm() <= reach * reach;
  if (!near_film) {
    std::ostringstream os;
    os << "seed " << config_.seed << ": the ball left the bag (farther than " << reach
       << " m from every film particle) at t=" << d_->time << " s";
    set_unstable(os.str());
    return false;
  }
  for (int i = 0; i < m_->nq; ++i) {
    if (!std::isfinite(d_->qpos[i])) {
      set_unstable("seed " + std::to_string(config_.seed) + ": NaN position");
      return false;
    }
  }
  return true;
}

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
mjtNum mujoco_clock() { return now_s(); }

// mjcb_time is process-wide: it stays set while any World profiles (sweep workers profile
// side by side) and is cleared when the last one stops, so unprofiled runs read no clock.
std::mutex profiling_mutex;
int profiling_worlds = 0;
void count_profiling_world(int delta) {
  std::lock_guard<std::mutex> lock(profiling_mutex);
  profiling_worlds += delta;
  mjcb_time = profiling_worlds > 0 ? mujoco_clock : nullptr;
}
}  // namespace

StepStats& StepStats::operator+=(const StepStats& o) {
  steps += o.steps, ncon += o.ncon, nefc += o.nefc, solver_iter += o.solver_iter;
  max_ncon = std::max(max_ncon, o.max_ncon), max_nefc = std::max(max_nefc, o.max_nefc);
  max_solver_iter = std::max(max_solver_iter, o.max_solver_iter);
  for (int i = 0; i < mjNTIMER; ++i) timer_s[i] += o.timer_s[i];
  step_s += o.step_s, capture_s += o.capture_s;
  return *this;
}

StepStats World::take_step_stats() {
  StepStats s = stats_;
  stats_ = StepStats{};
  return s;
}

void World::set_step_profiling(bool on) {
  if (on != profiling_) count_profiling_world(on ? 1 : -1);
  profiling_ = on;
  stats_ = StepStats{};
}

bool World::step(int n) { return profiling_ ? step_n<true>(n) : step_n<false>(n); }

// One loop for both: with kProfile the step's wall time, MuJoCo's timers and the World's own share
// (controls, capture model, stability checks) go into stats_; without it no clock is read.
template <bool kProfile>
bool World::step_n(int n) {
  for (int s = 0; s < n; ++s) {
    if (status_.unstable) return false;
    double t0 = 0, c = 0, own_s = 0;
    if constexpr (kProfile) {
      t0 = now_s();
      for (int i = 0; i < mjNTIMER; ++i) d_->timer[i].duration = 0;
    }
    try {
      mj_step1(m_, d_);
      if constexpr (kProfile) c = now_s();
      apply_controls();
      update_capture();
      if constexpr (kProfile) own_s = now_s() - c;
      mj_step2(m_, d_);
      if (step_observer_) step_observer_();
    } catch (const MujocoError& e) {
      // A fatal error in the step or its observer (e.g. the constraint stack overflowing): the
      // state is unusable, like a runaway one. The throw skipped the step's stack release.
      d_->pstack = 0;
      std::ostringstream os;
      os << "seed " << config_.seed << ": " << e.what() << " at t=" << d_->time << " s";
      set_unstable(os.str());
      return false;
    }
    if constexpr (kProfile) c = now_s();
    const bool ok = check_stability();
    if constexpr (kProfile) {
      const double t1 = now_s();
      own_s += t1 - c;
      ++stats_.steps;
      stats_.ncon += d_->ncon, stats_.nefc += d_->nefc, stats_.solver_iter += d_->solver_iter;
      stats_.max_ncon = std::max(stats_.max_ncon, d_->ncon);
      stats_.max_nefc = std::max(stats_.max_nefc, d_->nefc);
      stats_.max_solver_iter = std::max(stats_.max_solver_iter, d_->solver_iter);
      for (int i = 0; i < mjNTIMER; ++i) stats_.timer_s[i] += d_->timer[i].duration;
      stats_.step_s += t1 - t0;
      stats_.capture_s += own_s;
    }
    if (!ok) return false;
  }
  return true;
}

JointState World::joint_state() const {
  JointState s;
  s.stamp_s = d_->time;
  for (int i = 0; i < kArmDof; ++i) {
    s.q_rad[i] = d_->qpos[arm_qpos_[i]];
    s.qdot_rad_s[i] = d_->qvel[arm_dof_[i]];
  }
  s.gripper_opening_m = gripper_opening_m();
  s.gripper_force_n = capture_.captured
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
  for (std::size_t k = 0; k < film_body_.size(); ++k) out.push_back(film_position_W(static_cast<int>(k)));
  return out;
}

void World::set_particle_W(int k, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q = p_W - vec3(m_->body_pos + 3 * film_body_[k]);
  for (int c = 0; c < 3; ++c) {
    d_->qpos[film_qpos_[k] + c] = q[c];
    d_->qvel[film_dof_[k] + c] = 0;
  }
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
  s.fraction_above_lift =
      static_cast<double>(std::count_if(h.begin(), h.end(), [&](double v) { return v > lift_height_m; })) /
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
    if ((q.head<2>() - p).norm() < kCreaseRadiusM && q.z() - config_.table_z_m - 3 * r > kCreaseHeightM &&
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

std::shared_ptr<const CameraModel> World::camera_model() const {
  return std::make_shared<PinholeCameraModel>(make_camera_model(config_.camera, kPaperGraspZ));
}

// ---------------------------------------------------------------------------------------------
// Making the bag state.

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
  struct Tight { int eq = -1, tendon = -1; double l0 = 0, rest = 0; };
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
    const double ratio = bp.crumple_ratio_min + (bp.crumple_ratio_max - bp.crumple_ratio_min) * U(rng);
    const double lift = 0.01 + 0.02 * U(rng);
    const Eigen::Vector3d pa0 = film_position_W(a), pb0 = film_position_W(b);
    const int ks[2] = {a, b};
    const Eigen::Vector3d p0[2] = {pa0, pb0};
    const Eigen::Vector3d goal[2] = {pa0 + 0.5 * ratio * (pb0 - pa0), pb0 + 0.5 * ratio * (pa0 - pb0)};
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
// CG tolerance while a bag state is made (the MJCF's; SimConfig::solver_tolerance is the episode's).
constexpr double kSettleSolverTolerance = 1e-8;

std::string World::cache_key() const {
  std::ostringstream os;
  os << build_world_mjcf(config_, robot_) << "|" << config_.seed << "|" << to_string(config_.bag)
     << "|recipe " << kStateRecipeVersion;
  const std::size_t h = std::hash<std::string>{}(os.str());
  std::ostringstream name;
  name << "bag_" << to_string(config_.bag) << "_s" << config_.seed << "_" << std::hex << h << ".state";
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
  scale_film_damping(1.0);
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

// ---------------------------------------------------------------------------------------------
// State.

SimState World::save_state() const {
  SimState s;
  s.time_s = d_->time;
  s.qpos.assign(d_->qpos, d_->qpos + m_->nq);
  s.qvel.assign(d_->qvel, d_->qvel + m_->nv);
  s.act.assign(d_->act, d_->act + m_->na);
  s.mocap_pos.assign(d_->mocap_pos, d_->mocap_pos + 3 * m_->nmocap);
  s.mocap_quat.assign(d_->mocap_quat, d_->mocap_quat + 4 * m_->nmocap);
  s.ctrl.assign(d_->ctrl, d_->ctrl + m_->nu);
  s.eq_active.assign(m_->eq_active, m_->eq_active + m_->neq);
  s.eq_obj2id.assign(m_->eq_obj2id, m_->eq_obj2id + m_->neq);
  s.eq_data.assign(m_->eq_data, m_->eq_data + mjNEQDATA * m_->neq);
  s.tendon_range.assign(m_->tendon_range, m_->tendon_range + 2 * m_->ntendon);
  s.qacc_warmstart.assign(d_->qacc_warmstart, d_->qacc_warmstart + m_->nv);
  s.ball_radius_m = m_->geom_size[3 * ball_geom_];
  s.qdot_cmd = qdot_cmd_;
  s.gripper_target_m = gripper_target_m_;
  s.gripper_cmd_m = gripper_cmd_m_;
  s.gripper_force_n = gripper_force_n_;
  s.capture = capture_;
  return s;
}

void World::restore_state(const SimState& s) {
  // Every array copied into the model below must have the model's size.
  if (static_cast<int>(s.qpos.size()) != m_->nq || static_cast<int>(s.qvel.size()) != m_->nv ||
      static_cast<int>(s.act.size()) != m_->na || static_cast<int>(s.ctrl.size()) != m_->nu ||
      static_cast<int>(s.mocap_pos.size()) != 3 * m_->nmocap ||
      static_cast<int>(s.mocap_quat.size()) != 4 * m_->nmocap ||
      static_cast<int>(s.eq_active.size()) != m_->neq ||
      static_cast<int>(s.eq_obj2id.size()) != m_->neq ||
      static_cast<int>(s.eq_data.size()) != mjNEQDATA * m_->neq ||
      static_cast<int>(s.tendon_range.size()) != 2 * m_->ntendon)
    throw InputError("World::restore_state: the state is for another model (nq " +
                     std::to_string(s.qpos.size()) + ", expected " + std::to_string(m_->nq) + ")");
  mj_resetData(m_, d_);
  d_->time = s.time_s;
  std::copy(s.qpos.begin(), s.qpos.end(), d_->qpos);
  std::copy(s.qvel.begin(), s.qvel.end(), d_->qvel);
  std::copy(s.act.begin(), s.act.end(), d_->act);
  std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), d_->mocap_pos);
  std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), d_->mocap_quat);
  std::copy(s.ctrl.begin(), s.ctrl.end(), d_->ctrl);
  std::copy(s.eq_active.begin(), s.eq_active.end(), m_->eq_active);
  std::copy(s.eq_obj2id.begin(), s.eq_obj2id.end(), m_->eq_obj2id);
  std::copy(s.eq_data.begin(), s.eq_data.end(), m_->eq_data);
  std::copy(s.tendon_range.begin(), s.tendon_range.end(), m_->tendon_range);
  if (static_cast<int>(s.qacc_warmstart.size()) == m_->nv)
    std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d_->qacc_warmstart);
  m_->geom_size[3 * ball_geom_] = s.ball_radius_m;
  qdot_cmd_ = s.qdot_cmd;
  gripper_target_m_ = s.gripper_target_m;
  gripper_cmd_m_ = s.gripper_cmd_m;
  gripper_force_n_ = s.gripper_force_n;
  capture_ = s.capture;
  closing_ = gripper_cmd_m_ < gripper_opening_m() - 0.001 || capture_.decided;
  status_ = WorldStatus{};
  // A SimState does not carry a lift: a state restored while lifting (a candidate stopped in its
  // lift, then the next one tried from the settled state) starts with the episode's film damping.
  end_lift();
  mj_forward(m_, d_);
  // mj_forward writes normalised quaternions back into qpos (the ball's free joint); keep the
  // saved values bit for bit so that a restored state steps exactly like the one it came from.
  std::copy(s.qpos.begin(), s.qpos.end(), d_->qpos);
  if (static_cast<int>(s.qacc_warmstart.size()) == m_->nv)  // mj_forward may overwrite it too
    std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d_->qacc_warmstart);
}

namespace {
template <class T>
void write_vec(std::ostream& f, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_vec(std::istream& f, std::vector<T>& v, const std::string& path) {
  std::uint64_t n = 0;
  f.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!f || n > (1u << 24)) throw InputError("SimState: corrupt state file " + path);
  // The bytes must be in the file before the vector is sized by a length read from it.
  const std::streamoff here = f.tellg();
  f.seekg(0, std::ios::end);
  const std::streamoff left = f.tellg() - here;
  f.seekg(here);
  if (left < 0 || n > static_cast<std::uint64_t>(left) / sizeof(T))
    throw InputError("SimState: truncated state file " + path);
  v.resize(n);
  f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!f) throw InputError("SimState: truncated state file " + path);
}
constexpr std::uint32_t kStateMagic = 0xC1EA5B03;  // 03: a checksum trailer (durable_file.hpp)
}  // namespace

std::string SimState::to_bytes() const {
  // The capture state is not saved: cached states are taken with the gripper open.
  std::ostringstream f(std::ios::binary);
  f.write(reinterpret_cast<const char*>(&kStateMagic), sizeof kStateMagic);
  f.write(reinterpret_cast<const char*>(&time_s), sizeof time_s);
  write_vec(f, qpos), write_vec(f, qvel), write_vec(f, act), write_vec(f, mocap_pos);
  write_vec(f, mocap_quat), write_vec(f, ctrl), write_vec(f, eq_active), write_vec(f, eq_obj2id);
  write_vec(f, eq_data);
  write_vec(f, tendon_range);
  write_vec(f, qacc_warmstart);
  std::vector<double> extra = {ball_radius_m, gripper_target_m, gripper_cmd_m, gripper_force_n};
  for (int i = 0; i < kArmDof; ++i) extra.push_back(qdot_cmd[i]);
  write_vec(f, extra);
  return seal_with_checksum(f.str());
}

SimState SimState::from_bytes(std::string_view bytes, const std::string& path) {
  // The checksum first: a torn or damaged file is refused before any field is read from it.
  const std::string_view payload = open_sealed(bytes, "SimState: " + path);
  std::istringstream f(std::string(payload), std::ios::binary);
  std::uint32_t magic = 0;
  f.read(reinterpret_cast<char*>(&magic), sizeof magic);
  if (magic != kStateMagic) throw InputError("SimState: " + path + " is not a clearbag state file");
  SimState s;
  f.read(reinterpret_cast<char*>(&s.time_s), sizeof s.time_s);
  read_vec(f, s.qpos, path), read_vec(f, s.qvel, path), read_vec(f, s.act, path);
  read_vec(f, s.mocap_pos, path), read_vec(f, s.mocap_quat, path), read_vec(f, s.ctrl, path);
  read_vec(f, s.eq_active, path), read_vec(f, s.eq_obj2id, path), read_vec(f, s.eq_data, path);
  read_vec(f, s.tendon_range, path), read_vec(f, s.qacc_warmstart, path);
  std::vector<double> extra;
  read_vec(f, extra, path);
  if (extra.size() != 4 + kArmDof) throw InputError("SimState: corrupt state file " + path);
  if (f.peek() != std::char_traits<char>::eof()) throw InputError("SimState: trailing bytes in " + path);
  s.ball_radius_m = extra[0], s.gripper_target_m = extra[1], s.gripper_cmd_m = extra[2];
  s.gripper_force_n = extra[3];
  for (int i = 0; i < kArmDof; ++i) s.qdot_cmd[i] = extra[4 + i];
  return s;
}

void SimState::save(const std::string& path) const {
  // Written beside the target and renamed over it: a sweep worker (or another sweep task sharing
  // the cache) that reads the file meanwhile sees no file or the whole of it, never a part; two
  // that settle the same seed write the same bytes, and the last rename wins.
  write_file_atomically(path, to_bytes());
}

SimState SimState::load(const std::string& path) { return from_bytes(read_whole_file(path), path); }

}  // namespace clearbag::sim

// The World: the model built from the SimConfig, the commands, the step loop and its stability
// checks. The capture model, the bag set-up, ground truth, state I/O and the step profile are in
// their own files (see world.hpp).
#include "clearbag/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/mujoco_errors.hpp"
#include "world_internal.hpp"

namespace clearbag::sim {

using detail::now_s;
using detail::require_id;
using detail::vec3;

namespace {

constexpr double kArmKv[kArmDof] = {150, 150, 80, 80,
                                    20,  20,  20};  // velocity servo gains [N m s/rad]
constexpr double kFingerKp = 2000.0;                // [N/m]
constexpr double kFingerKd = 20.0;                  // [N s/m]
constexpr double kFingerSpeed = 0.1;                // opening speed [m/s]
constexpr double kPaperGraspZ = -0.015;

const char* warning_name(int i) {
  switch (i) {
    case mjWARN_INERTIA:
      return "INERTIA";
    case mjWARN_CONTACTFULL:
      return "CONTACTFULL";
    case mjWARN_CNSTRFULL:
      return "CNSTRFULL";
    case mjWARN_VGEOMFULL:
      return "VGEOMFULL";
    case mjWARN_BADQPOS:
      return "BADQPOS";
    case mjWARN_BADQVEL:
      return "BADQVEL";
    case mjWARN_BADQACC:
      return "BADQACC";
    case mjWARN_BADCTRL:
      return "BADCTRL";
    default:
      return "OTHER";
  }
}

}  // namespace

World::World(const SimConfig& config)
    : config_(config), robot_(sawyer_description()), bag_(make_bag_layout(config.bag_params)) {
  install_mujoco_handlers();
  config_.validate();
  const std::string xml = build_world_mjcf(config_, robot_);
  m_ = detail::compiled_model_copy(xml);
  data_key_ = std::hash<std::string>{}(xml);
  d_ = detail::take_data(data_key_, m_);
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
    const int j = m_->body_jntadr[b];
    film_qpos_.push_back(m_->jnt_qposadr[j]);
    film_dof_.push_back(m_->jnt_dofadr[j]);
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
  m_->opt.timestep =
      config_.episode_timestep_s > 0 ? config_.episode_timestep_s : config_.timestep_s;
  m_->opt.iterations = config_.solver_iterations;
  m_->opt.tolerance = config_.solver_tolerance;
  status_.peak_speed = 0;  // the episode's peak, not the settling's
  status_.peak_speed_dof = -1;
}

World::ScratchData World::scratch_data() const {
  const std::size_t key = data_key_;
  mjData* d = detail::take_data(key, m_);
  if (!d) throw std::runtime_error("clearbag sim: mj_makeData failed");
  return ScratchData(d, [key](mjData* p) { detail::give_data(key, p); });
}

World::~World() {
  set_step_profiling(false);
  detail::give_data(data_key_, d_);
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
  const double open = std::isfinite(c.opening_m)
                          ? std::clamp(c.opening_m, 0.0, kGripper.max_opening_m)
                          : gripper_cmd_m_;
  if (std::isfinite(c.max_force_n) && c.max_force_n > 0)
    gripper_force_n_ = std::min(c.max_force_n, 40.0);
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
    const double tau =
        d_->qfrc_bias[arm_dof_[i]] + kArmKv[i] * (qdot_cmd_[i] - d_->qvel[arm_dof_[i]]);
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

void World::set_unstable(std::string reason) {
  status_.unstable = true;
  status_.reason = std::move(reason);
}

bool World::check_stability() {
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d_->warning[i].number > 0) {
      std::ostringstream os;
      os << "seed " << config_.seed << ": MuJoCo warning " << warning_name(i)
         << " at t=" << d_->time << " s";
      set_unstable(os.str());
      return false;
    }
  }
  // A runaway grows; a contact's kick decays. A film particle squeezed between a tape pad and the
  // table, or whipped in the lift, is shot out at up to 5.5 m/s for one step and is back under 2
  // m/s within three (docs/sim.md, "Stability"). So speed over the cap is a runaway
  // when some DoF stays over it for max_speed_steps steps in a row, or passes twice the cap at
  // once.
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
      os << "seed " << config_.seed << ": runaway or NaN velocity " << d_->qvel[i] << " at dof "
         << i << ", t=" << d_->time << " s";
      set_unstable(os.str());
      return false;
    }
    if (v > cap && (fastest < 0 || v > std::abs(d_->qvel[fastest]))) fastest = i;
  }
  status_.fast_steps = fastest >= 0 ? status_.fast_steps + 1 : 0;
  if (status_.fast_steps >= config_.max_speed_steps) {
    std::ostringstream os;
    os << "seed " << config_.seed << ": runaway or NaN velocity " << d_->qvel[fastest] << " at dof "
       << fastest << ", t=" << d_->time << " s (over the cap " << status_.fast_steps
       << " steps in a row)";
    set_unstable(os.str());
    return false;
  }
  // The ball never leaves the bag (it is sealed): a ball farther than two particle pitches from
  // every film particle has passed between them (the film has no geometry between its
  // particles), which is a failure of the model, not an outcome.
  const Eigen::Vector3d ball = ball_position_W();
  const double reach =
      config_.bag_params.ball_radius_m + 2.0 * std::max(bag_.pitch_x_m, bag_.pitch_y_m);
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

std::shared_ptr<const CameraModel> World::camera_model() const {
  return std::make_shared<PinholeCameraModel>(make_camera_model(config_.camera, kPaperGraspZ));
}

}  // namespace clearbag::sim

#include "clearbag/control/kinematic_robot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::control {

namespace {
void require(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    std::ostringstream m;
    m << "KinematicRobotConfig." << field << ": expected " << expected << ", got " << got;
    throw ConfigError(m.str());
  }
}
}  // namespace

void KinematicRobotConfig::validate() const {
  require(std::isfinite(period_s) && period_s > 0.0 && period_s <= 0.1, "period_s", "(0, 0.1] s",
          period_s);
  require(delay_cycles >= 0 && delay_cycles <= 1000, "delay_cycles", "0..1000", delay_cycles);
  require(std::isfinite(velocity_noise_rad_s) && velocity_noise_rad_s >= 0.0,
          "velocity_noise_rad_s", "a finite value >= 0", velocity_noise_rad_s);
  require(std::isfinite(position_noise_rad) && position_noise_rad >= 0.0, "position_noise_rad",
          "a finite value >= 0", position_noise_rad);
  require(std::isfinite(gripper_speed_m_s) && gripper_speed_m_s > 0.0, "gripper_speed_m_s",
          "> 0 m/s", gripper_speed_m_s);
  require(std::isfinite(gripper_max_opening_m) && gripper_max_opening_m > 0.0,
          "gripper_max_opening_m", "> 0 m", gripper_max_opening_m);
  if (object_width_m)
    require(std::isfinite(*object_width_m) && *object_width_m >= 0.0 &&
                *object_width_m <= gripper_max_opening_m,
            "object_width_m", "in [0, gripper_max_opening_m]", *object_width_m);
  require(max_time_s > 0.0, "max_time_s", "> 0 s", max_time_s);
}

KinematicRobot::KinematicRobot(const ArmModel& model, const JointVector& q0,
                               const KinematicRobotConfig& config)
    : model_(model), config_(config), q_(q0), rng_(config.seed) {
  config_.validate();
  if (!q0.allFinite()) throw InputError("KinematicRobot: initial joint angles q0 are not finite");
  q_ = q0.cwiseMax(model_.lower_rad).cwiseMin(model_.upper_rad);
  opening_m_ = config_.gripper_max_opening_m;
  gripper_command_.opening_m = opening_m_;
}

JointState KinematicRobot::read_state() {
  JointState s;
  s.stamp_s = t_;
  s.q_rad = q_;
  if (config_.position_noise_rad > 0.0)
    for (int i = 0; i < kArmDof; ++i) s.q_rad[i] += config_.position_noise_rad * normal_(rng_);
  s.qdot_rad_s = qdot_;
  s.gripper_opening_m = opening_m_;
  s.gripper_force_n = force_n_;
  return s;
}

void KinematicRobot::command_joint_velocity(const JointVector& qdot) {
  // a real arm would refuse a NaN command; the kinematic one holds still
  latest_command_ = qdot.allFinite() ? qdot : JointVector::Zero();
}

void KinematicRobot::command_gripper(const GripperCommand& c) {
  if (std::isfinite(c.opening_m) && std::isfinite(c.max_force_n)) gripper_command_ = c;
}

bool KinematicRobot::wait_for_next_cycle() {
  const double h = config_.period_s;
  // delay line: the command given now acts delay_cycles cycles later
  pending_.push_back(latest_command_);
  JointVector qdot = JointVector::Zero();
  if (static_cast<int>(pending_.size()) > config_.delay_cycles) {
    qdot = pending_.front();
    pending_.pop_front();
  }
  if (config_.velocity_noise_rad_s > 0.0)
    for (int i = 0; i < kArmDof; ++i) qdot[i] += config_.velocity_noise_rad_s * normal_(rng_);
  qdot = qdot.cwiseMax(-model_.velocity_limit_rad_s).cwiseMin(model_.velocity_limit_rad_s);
  const JointVector q_next = (q_ + h * qdot).cwiseMax(model_.lower_rad).cwiseMin(model_.upper_rad);
  qdot_ = (q_next - q_) / h;
  q_ = q_next;

  // gripper: move toward the target, stop on the object
  const double target = std::clamp(gripper_command_.opening_m, 0.0, config_.gripper_max_opening_m);
  const double step = config_.gripper_speed_m_s * h;
  double next = opening_m_ + std::clamp(target - opening_m_, -step, step);
  force_n_ = 0.0;
  if (config_.object_width_m && next < *config_.object_width_m &&
      target < *config_.object_width_m) {
    next = std::max(next, std::min(opening_m_, *config_.object_width_m));
    if (next <= *config_.object_width_m + 1e-12)
      force_n_ = std::max(0.0, gripper_command_.max_force_n);
  }
  opening_m_ = next;
  t_ += h;
  return t_ < config_.max_time_s;
}

}  // namespace clearbag::control

#include "clearbag/control/homing.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::control {

void HomingConfig::validate() const {
  auto bad = [](const char* field, double v, const char* expected) {
    std::ostringstream os;
    os << "HomingConfig." << field << " = " << v << ": expected " << expected;
    throw ConfigError(os.str());
  };
  if (!(std::isfinite(gain_1_s) && gain_1_s > 0)) bad("gain_1_s", gain_1_s, "> 0 1/s");
  if (!(std::isfinite(speed_ratio) && speed_ratio > 0 && speed_ratio <= 1))
    bad("speed_ratio", speed_ratio, "in (0, 1]");
  if (!(std::isfinite(tolerance_rad) && tolerance_rad > 0))
    bad("tolerance_rad", tolerance_rad, "> 0 rad");
}

HomingController::HomingController(const ArmModel& model, const JointVector& q_home_rad,
                                   const HomingConfig& config, const ControllerConfig& controller)
    : model_(model), q_home_(q_home_rad), config_(config), controller_(controller), ws_(model_) {
  config_.validate();
  controller_.validate();
  if (!q_home_.allFinite()) throw ConfigError("HomingController: q_home is not finite");
  vmax_ =
      config_.speed_ratio * controller_.velocity_limit_rad_s.cwiseMin(model_.velocity_limit_rad_s);
}

void HomingController::set_period_s(double period_s) noexcept {
  if (std::isfinite(period_s) && period_s > 0.0 && period_s <= 0.1) controller_.period_s = period_s;
}

bool HomingController::at_home(const JointVector& q_rad) const {
  return q_rad.allFinite() && (q_rad - q_home_).cwiseAbs().maxCoeff() <= config_.tolerance_rad;
}

JointVector HomingController::step(const JointVector& q) noexcept {
  if (!q.allFinite()) return JointVector::Zero();
  const double h = controller_.period_s;
  JointVector qdot = config_.gain_1_s * (q_home_ - q);
  // joint position limits: stop at (limit - margin) within one period
  for (int i = 0; i < kArmDof; ++i) {
    const double hi = model_.upper_rad[i] - controller_.joint_limit_margin_rad;
    const double lo = model_.lower_rad[i] + controller_.joint_limit_margin_rad;
    if (qdot[i] > 0.0 && q[i] + qdot[i] * h > hi) qdot[i] = std::max(0.0, (hi - q[i]) / h);
    if (qdot[i] < 0.0 && q[i] + qdot[i] * h < lo) qdot[i] = std::min(0.0, (lo - q[i]) / h);
  }
  // saturation at speed_ratio x the limits, keeping the direction
  const double ratio = (qdot.cwiseAbs().array() / vmax_.array()).maxCoeff();
  if (ratio > 1.0) qdot /= ratio;
  // the floor, on the step actually commanded
  forward_kinematics(model_, q, ws_);
  const double z_now = ws_.X_WE.translation().z();
  forward_kinematics(model_, q + qdot * h, ws_);
  const double z_next = ws_.X_WE.translation().z();
  const double floor_z = controller_.floor_z_m;
  if (z_next < z_now && z_next < floor_z)
    qdot *= z_now > floor_z ? std::clamp((z_now - floor_z) / (z_now - z_next), 0.0, 1.0) : 0.0;
  if (!qdot.allFinite()) return JointVector::Zero();
  return qdot.cwiseMax(-vmax_).cwiseMin(vmax_);
}

}  // namespace clearbag::control

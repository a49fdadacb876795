// Uses the installed clearbag::control: forward kinematics of the Sawyer at its neutral pose.
// Exits 0 when the tool point is where docs/frames.md says, 1 otherwise.
#include <cstdio>

#include "clearbag/control/kinematics.hpp"

int main() {
  using namespace clearbag::control;
  const ArmModel model(clearbag::sawyer_description());
  KinematicsWorkspace ws(model);
  forward_kinematics(model, model.q_neutral, ws);
  const Eigen::Vector3d p_WE = ws.X_WE.translation();
  const Eigen::Vector3d expected(0.450, 0.160, 0.066);  // [m], docs/frames.md "The neutral pose"
  std::printf("p_WE at q_neutral = (%.3f, %.3f, %.3f) m\n", p_WE.x(), p_WE.y(), p_WE.z());
  return (p_WE - expected).cwiseAbs().maxCoeff() < 1e-3 ? 0 : 1;
}

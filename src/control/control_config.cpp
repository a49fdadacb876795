#include "clearbag/control/control_config.hpp"

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::control {

void ControlConfig::validate() const {
  cell.validate();
  executor.validate();  // includes executor.controller
  denoiser.validate();
  kinematic_robot.validate();
}

}  // namespace clearbag::control

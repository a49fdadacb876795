#include "clearbag/control/control_config.hpp"

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::control {

void ControlConfig::validate() const {
  if (!(std::isfinite(tool_length_m) && tool_length_m >= 0.0 && tool_length_m <= 0.5))
    throw ConfigError("ControlConfig.tool_length_m: expected [0, 0.5] m, got " +
                      std::to_string(tool_length_m));
  executor.validate();  // includes executor.controller
  denoiser.validate();
  kinematic_robot.validate();
}

}  // namespace clearbag::control

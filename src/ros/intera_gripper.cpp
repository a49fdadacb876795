// GripperCommand <-> Intera IO messages for Sawyer's electric gripper.
#include "clearbag/ros/intera_gripper.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::ros {

void InteraGripperConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("robot.intera_gripper." + what); };
  if (command_topic.empty()) bad("command_topic: must not be empty");
  if (state_topic.empty()) bad("state_topic: must not be empty");
  if (!(std::isfinite(min_position_m) && min_position_m >= 0.0))
    bad("min_position_m: expected >= 0 m");
  if (!(std::isfinite(max_position_m) && max_position_m > min_position_m))
    bad("max_position_m: expected finite and > min_position_m");
  if (device != "electric" && device != "clicksmart")
    bad("device: expected electric or clicksmart, got '" + device + "'");
  if (grip_signal.empty()) bad("grip_signal: must not be empty");
  if (!(std::isfinite(grip_below_m) && grip_below_m > 0)) bad("grip_below_m: expected > 0 m");
  if (!(std::isfinite(max_holding_force_n) && max_holding_force_n >= 0 &&
        max_holding_force_n <= 10))
    bad("max_holding_force_n: expected in [0, 10] N (Intera's electric gripper)");
}

std::optional<intera_core_msgs::IOComponentCommand> intera_gripper_command(
    const GripperCommand& command, double stamp_s, const InteraGripperConfig& config) {
  if (!std::isfinite(command.opening_m) || !std::isfinite(stamp_s)) return std::nullopt;
  nlohmann::json args;
  if (config.device == "clicksmart") {
    args["signals"][config.grip_signal] = {{"format", {{"type", "bool"}}},
                                           {"data", {command.opening_m < config.grip_below_m}}};
  } else {
    const double position_m =
        std::clamp(command.opening_m, config.min_position_m, config.max_position_m);
    const double force_n = std::isfinite(command.max_force_n)
                               ? std::clamp(command.max_force_n, 0.0, config.max_holding_force_n)
                               : config.max_holding_force_n;
    args["signals"]["holding_force_n"] = {{"format", {{"type", "float"}}}, {"data", {force_n}}};
    args["signals"]["position_m"] = {{"format", {{"type", "float"}}}, {"data", {position_m}}};
  }
  intera_core_msgs::IOComponentCommand msg;
  msg.time = ::ros::Time(std::max(0.0, stamp_s));
  msg.op = "set";
  msg.args = args.dump();
  return msg;
}

intera_core_msgs::IOComponentCommand intera_gripper_calibrate_command(double stamp_s) {
  nlohmann::json args;
  args["signals"]["calibrate"] = {{"format", {{"type", "bool"}}}, {"data", {true}}};
  intera_core_msgs::IOComponentCommand msg;
  msg.time = ::ros::Time(std::isfinite(stamp_s) ? std::max(0.0, stamp_s) : 0.0);
  msg.op = "set";
  msg.args = args.dump();
  return msg;
}

std::optional<InteraGripperReading> intera_gripper_reading(
    const intera_core_msgs::IODeviceStatus& status) {
  InteraGripperReading r;
  r.device_ready = status.device.status.tag == intera_core_msgs::IOStatus::READY;
  for (const auto& s : status.signals) {
    std::optional<bool>* flag = s.name == "is_calibrated"                       ? &r.is_calibrated
                                : s.name == "is_moving"                         ? &r.is_moving
                                : s.name == "has_error"                         ? &r.has_error
                                : (s.name == "is_gripping" || s.name == "grip") ? &r.gripping
                                                                                : nullptr;
    if (flag) {
      const nlohmann::json data =
          nlohmann::json::parse(s.data, nullptr, /*allow_exceptions=*/false);
      if (!data.is_array() || data.empty() || !data[0].is_boolean()) return std::nullopt;
      *flag = data[0].get<bool>();
      continue;
    }
    std::optional<double>* target = s.name == "position_response_m" ? &r.opening_m
                                    : s.name == "force_response_n"  ? &r.force_n
                                                                    : nullptr;
    if (!target) continue;
    const nlohmann::json data = nlohmann::json::parse(s.data, nullptr, /*allow_exceptions=*/false);
    if (!data.is_array() || data.empty() || !data[0].is_number()) return std::nullopt;
    const double v = data[0].get<double>();
    if (!std::isfinite(v)) return std::nullopt;
    *target = v;
  }
  r.ready = r.is_calibrated
                ? (*r.is_calibrated && !r.has_error.value_or(false) && !r.is_moving.value_or(false))
                : r.device_ready;
  return r;
}

}  // namespace clearbag::ros

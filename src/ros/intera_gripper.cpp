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
  if (!(std::isfinite(min_position_m) && min_position_m >= 0.0)) bad("min_position_m: expected >= 0 m");
  if (!(std::isfinite(max_position_m) && max_position_m > min_position_m))
    bad("max_position_m: expected finite and > min_position_m");
}

std::optional<intera_core_msgs::IOComponentCommand> intera_gripper_command(const GripperCommand& command,
                                                                           double stamp_s,
                                                                           const InteraGripperConfig& config) {
  if (!std::isfinite(command.opening_m) || !std::isfinite(stamp_s)) return std::nullopt;
  const double position_m = std::clamp(command.opening_m, config.min_position_m, config.max_position_m);
  nlohmann::json args;
  args["signals"]["position_m"] = {{"format", {{"type", "float"}}}, {"data", {position_m}}};
  intera_core_msgs::IOComponentCommand msg;
  msg.time = ::ros::Time(std::max(0.0, stamp_s));
  msg.op = "set";
  msg.args = args.dump();
  return msg;
}

std::optional<InteraGripperReading> intera_gripper_reading(const intera_core_msgs::IODeviceStatus& status) {
  InteraGripperReading r;
  r.ready = status.device.status.tag == intera_core_msgs::IOStatus::READY;
  for (const auto& s : status.signals) {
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
  return r;
}

}  // namespace clearbag::ros

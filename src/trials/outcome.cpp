#include "clearbag/trials/outcome.hpp"

#include <array>
#include <initializer_list>
#include <type_traits>
#include <utility>

#include "clearbag/core/errors.hpp"

namespace clearbag::trials {

namespace {
constexpr std::array<std::pair<FailureMode, const char*>, 10> kModeNames{{
    {FailureMode::kNone, "none"},
    {FailureMode::kNoGraspFound, "no_grasp_found"},
    {FailureMode::kMissed, "missed"},
    {FailureMode::kSlippedWhileClosing, "slipped_while_closing"},
    {FailureMode::kSlippedWhileLifting, "slipped_while_lifting"},
    {FailureMode::kBallOnly, "ball_only"},
    {FailureMode::kCollision, "collision"},
    {FailureMode::kJointLimit, "joint_limit"},
    {FailureMode::kTimeout, "timeout"},
    {FailureMode::kUnstable, "unstable"},
}};

template <typename T>
T field(const nlohmann::json& j, const char* name) {
  if (!j.contains(name))
    throw InputError(std::string("trial record: missing field '") + name + "'");
  const nlohmann::json& v = j.at(name);
  // get<integer> of a JSON float is a plain cast (undefined for 1e300): integers must be integers.
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (!(std::is_unsigned_v<T> ? v.is_number_unsigned() : v.is_number_integer()))
      throw InputError(std::string("trial record: field '") + name + "' must be an integer" +
                       (std::is_unsigned_v<T> ? " >= 0" : "") + ", got " + v.dump());
  }
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("trial record: field '") + name + "' is malformed: " + e.what());
  }
}
// A field that may be absent (then `fallback`); present, it must have the right type.
template <typename T>
T optional_field(const nlohmann::json& j, const char* name, T fallback) {
  return j.contains(name) ? field<T>(j, name) : fallback;
}
}  // namespace

const char* to_string(Tips t) { return t == Tips::kRubber ? "rubber" : "tape"; }
const char* to_string(Bag b) { return b == Bag::kFlat ? "flat" : "crumpled"; }
const char* to_string(Fidelity f) { return f == Fidelity::kPinch ? "pinch" : "full"; }

namespace {
template <class E>
E parse_name(const std::string& s, const std::string& what, std::initializer_list<E> values) {
  std::string names;
  for (E v : values) {
    if (s == to_string(v)) return v;
    names += (names.empty() ? "" : " or ") + std::string(to_string(v));
  }
  throw ConfigError(what + ": unknown value '" + s + "' (expected " + names + ")");
}
}  // namespace

Tips parse_tips(const std::string& s, const std::string& what) {
  return parse_name(s, what, {Tips::kRubber, Tips::kTape});
}
Bag parse_bag(const std::string& s, const std::string& what) {
  return parse_name(s, what, {Bag::kFlat, Bag::kCrumpled});
}
Fidelity parse_fidelity(const std::string& s, const std::string& what) {
  return parse_name(s, what, {Fidelity::kPinch, Fidelity::kFull});
}

std::string TrialSpec::key() const {
  return planner + "/" + to_string(tips) + "/" + to_string(bag) + "/" + std::to_string(seed);
}

const char* to_string(FailureMode m) {
  for (const auto& [mode, name] : kModeNames)
    if (mode == m) return name;
  return "unknown";
}

FailureMode failure_mode_from_string(const std::string& s) {
  for (const auto& [mode, name] : kModeNames)
    if (s == name) return mode;
  throw InputError("unknown failure mode '" + s + "'");
}

nlohmann::json to_json(const TrialOutcome& o) {
  nlohmann::json j;
  j["planner"] = o.spec.planner;
  j["tips"] = to_string(o.spec.tips);
  j["bag"] = to_string(o.spec.bag);
  j["seed"] = o.spec.seed;
  j["fidelity"] = to_string(o.spec.fidelity);
  j["success"] = o.success;
  j["failure"] = to_string(o.failure);
  if (o.grasp) {
    j["grasp"] = {{"p_WG", {o.grasp->p_WG.x(), o.grasp->p_WG.y(), o.grasp->p_WG.z()}},
                  {"theta", o.grasp->theta_rad}};
  } else {
    j["grasp"] = nullptr;
  }
  j["decide_time_s"] = o.decide_time_s;
  j["landed_on"] = o.landed_on;
  j["wall_time_s"] = o.wall_time_s;
  j["details"] = o.details;
  return j;
}

TrialOutcome outcome_from_json(const nlohmann::json& j) {
  TrialOutcome o;
  o.spec.planner = field<std::string>(j, "planner");
  try {
    o.spec.tips = parse_tips(field<std::string>(j, "tips"), "trial record: field 'tips'");
    o.spec.bag = parse_bag(field<std::string>(j, "bag"), "trial record: field 'bag'");
    o.spec.fidelity = parse_fidelity(optional_field<std::string>(j, "fidelity", "pinch"),
                                     "trial record: field 'fidelity'");
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
  o.spec.seed = field<std::uint64_t>(j, "seed");
  o.success = field<bool>(j, "success");
  o.failure = failure_mode_from_string(field<std::string>(j, "failure"));
  if (j.contains("grasp") && !j["grasp"].is_null()) {
    const auto p = field<std::vector<double>>(j["grasp"], "p_WG");
    if (p.size() != 3) throw InputError("trial record: grasp.p_WG must have 3 entries");
    o.grasp = GraspPose{{p[0], p[1], p[2]}, field<double>(j["grasp"], "theta")};
  }
  o.decide_time_s = optional_field<double>(j, "decide_time_s", 0.0);
  o.landed_on = optional_field<std::string>(j, "landed_on", "");
  o.wall_time_s = optional_field<double>(j, "wall_time_s", 0.0);
  if (j.contains("details")) o.details = j["details"];
  return o;
}

}  // namespace clearbag::trials

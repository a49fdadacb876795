#include "clearbag/calib/calibration_poses.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::calib {

std::vector<JointVector> read_calibration_poses(const std::string& path) {
  const auto j = nlohmann::json::parse(read_whole_file(path), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("poses") || !j["poses"].is_array())
    throw InputError(path + ": expected a JSON object with a \"poses\" list");
  std::vector<JointVector> poses;
  for (std::size_t i = 0; i < j["poses"].size(); ++i) {
    const auto& p = j["poses"][i];
    const std::string what = path + ": pose " + std::to_string(i + 1);
    if (!p.is_object() || !p.contains("q_rad") || !p["q_rad"].is_array() ||
        p["q_rad"].size() != static_cast<std::size_t>(kArmDof))
      throw InputError(what + ": expected {\"q_rad\": [7 joint angles]}");
    JointVector q;
    for (int k = 0; k < kArmDof; ++k) {
      if (!p["q_rad"][k].is_number()) throw InputError(what + ": q_rad holds a non-number");
      q[k] = p["q_rad"][k].get<double>();
    }
    if (!q.allFinite()) throw InputError(what + ": q_rad is not finite");
    poses.push_back(q);
  }
  if (poses.empty()) throw InputError(path + ": the pose list is empty");
  return poses;
}

namespace {
std::string vec_text(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "(" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
  return os.str();
}

// Why q may not be visited, or "".
std::string refuse_sample(const control::ArmModel& model, const control::RobotCell& cell,
                          const JointVector& q, const PathCheckOptions& o,
                          control::KinematicsWorkspace& ws) {
  for (int k = 0; k < kArmDof; ++k)
    if (q[k] < model.lower_rad[k] + o.joint_margin_rad ||
        q[k] > model.upper_rad[k] - o.joint_margin_rad) {
      std::ostringstream os;
      os << "joint right_j" << k << " at " << q[k] << " rad is outside its limits ["
         << model.lower_rad[k] << ", " << model.upper_rad[k] << "] less " << o.joint_margin_rad
         << " rad";
      return os.str();
    }
  control::forward_kinematics(model, q, ws);
  const Eigen::Vector3d p_WE = ws.X_WE.translation();
  if (!cell.workspace.contains(p_WE))
    return "the tool point " + vec_text(p_WE) + " is outside the workspace box " +
           vec_text(cell.workspace.min_W) + " - " + vec_text(cell.workspace.max_W);
  if (p_WE.z() < cell.floor_z_m)
    return "the tool point " + vec_text(p_WE) +
           " is below the floor z = " + std::to_string(cell.floor_z_m) + " m";
  return "";
}
}  // namespace

std::optional<std::string> check_calibration_path(const control::ArmModel& model,
                                                  const control::RobotCell& cell,
                                                  const std::optional<JointVector>& q_start,
                                                  const std::vector<JointVector>& poses,
                                                  const PathCheckOptions& options) {
  if (!(std::isfinite(options.max_step_rad) && options.max_step_rad > 0))
    return "PathCheckOptions.max_step_rad must be > 0";
  control::KinematicsWorkspace ws(model);
  const std::string n = std::to_string(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string why = refuse_sample(model, cell, poses[i], options, ws);
    if (!why.empty()) return "pose " + std::to_string(i + 1) + " of " + n + ": " + why;
  }
  if (q_start && !q_start->allFinite()) return "the arm's joint angles are not finite";
  // The segments: from the arm's angles (when known) to pose 1, then pose i to pose i + 1.
  for (std::size_t i = q_start ? 0 : 1; i < poses.size(); ++i) {
    const JointVector& a = i == 0 ? *q_start : poses[i - 1];
    const JointVector& b = poses[i];
    const int steps = std::max(
        1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / options.max_step_rad)));
    for (int s = 1; s < steps; ++s) {
      const JointVector q = a + (b - a) * (static_cast<double>(s) / steps);
      const std::string why = refuse_sample(model, cell, q, options, ws);
      if (why.empty()) continue;
      const std::string from = i == 0 ? "the arm's joint angles" : "pose " + std::to_string(i);
      return "the move from " + from + " to pose " + std::to_string(i + 1) + " of " + n +
             " passes where " + why;
    }
  }
  return std::nullopt;
}

}  // namespace clearbag::calib

// clearbag track: run the PD controller on the kinematic robot. (Owned by the control module.)
//
// Exit codes: 0 goal reached within 1 mm and 0.01 rad; 2 bad input (NaN or malformed goal, flags
// out of range); 3 goal not reached (unreachable: beyond the arm's reach, below the workspace floor,
// or the error did not converge within duration + settle time).
#include <nlohmann/json.hpp>

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "clearbag/control/track.hpp"
#include "clearbag/core/errors.hpp"
#include "commands.hpp"

namespace clearbag::cli {
namespace {

struct TrackOptions {
  std::string goal;
  double duration_s = 10.0;
  double rate_hz = 200.0;
  double settle_s = 5.0;
  double tool_length_m = control::kDefaultToolLengthM;
  int delay_cycles = 0;
  double noise_rad_s = 0.0;
  bool json = false;
};

GraspPose parse_goal(const std::string& text) {
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw InputError("--goal: '" + item + "' is not a number (expected x,y,z,theta in m and rad)");
    }
  }
  if (v.size() != 4)
    throw InputError("--goal: expected 4 comma-separated values x,y,z,theta, got " +
                     std::to_string(v.size()) + " in '" + text + "'");
  GraspPose g;
  g.p_WG << v[0], v[1], v[2];
  g.theta_rad = v[3];
  return g;
}

void run_track(const TrackOptions& o) {
  control::TrackRequest req;
  req.goal = parse_goal(o.goal);
  req.duration_s = o.duration_s;
  req.rate_hz = o.rate_hz;
  req.settle_s = o.settle_s;
  req.robot.delay_cycles = o.delay_cycles;
  req.robot.velocity_noise_rad_s = o.noise_rad_s;
  req.validate();  // InputError -> exit 2 before anything is built
  if (!(o.tool_length_m >= 0.0 && o.tool_length_m <= 0.5))
    throw InputError("--tool-length: expected [0, 0.5] m, got " + std::to_string(o.tool_length_m));
  const control::ArmModel model(control::sawyer_description(o.tool_length_m));
  const control::TrackResult r = control::track_goal(model, model.q_neutral, req);

  nlohmann::json counts;
  for (int s = 0; s < control::kControlStatusCount; ++s)
    counts[control::to_string(static_cast<control::ControlStatus>(s))] = r.status_counts[s];
  if (o.json) {
    nlohmann::json j;
    j["reached"] = r.reached;
    if (!r.reached) j["failure"] = r.failure;
    j["final_position_error_m"] = r.final_position_error_m;
    j["final_angle_error_rad"] = r.final_angle_error_rad;
    j["max_joint_speed_ratio"] = r.max_joint_speed_ratio;
    j["max_abs_qdot_rad_s"] = std::vector<double>(r.max_abs_qdot_rad_s.data(), r.max_abs_qdot_rad_s.data() + kArmDof);
    j["velocity_limits_rad_s"] =
        std::vector<double>(r.velocity_limits_rad_s.data(), r.velocity_limits_rad_s.data() + kArmDof);
    j["status_counts"] = counts;
    j["steps"] = r.steps;
    j["time_s"] = r.time_s;
    const Eigen::Vector3d p = r.X_WE_final.translation(), g = r.X_WE_goal.translation();
    j["p_WE_final_m"] = {p.x(), p.y(), p.z()};
    j["p_WE_goal_m"] = {g.x(), g.y(), g.z()};
    j["q_final_rad"] = std::vector<double>(r.q_final_rad.data(), r.q_final_rad.data() + kArmDof);
    std::cout << j.dump() << "\n";
  } else {
    std::cout << (r.reached ? "reached" : "NOT reached") << " after " << r.time_s << " s (" << r.steps
              << " steps at " << o.rate_hz << " Hz)\n";
    if (!r.reached) std::cout << "  " << r.failure << "\n";
    std::cout << std::setprecision(4) << "  final position error  " << r.final_position_error_m * 1e3
              << " mm\n  final angle error     " << r.final_angle_error_rad << " rad\n"
              << "  max |qdot| / limit    " << r.max_joint_speed_ratio << "\n  status counts        ";
    for (auto it = counts.begin(); it != counts.end(); ++it) std::cout << " " << it.key() << "=" << it.value();
    std::cout << "\n";
  }
  if (!r.reached) {
    if (!o.json) std::cerr << "clearbag track: " << r.failure << "\n";
    exit_code() = kExitFailure;
  }
}

}  // namespace

void add_track_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "track",
      "Drive the kinematic Sawyer from its neutral pose to a tool pose with the PD controller.\n"
      "Exit: 0 reached (< 1 mm, < 0.01 rad), 2 bad input (e.g. NaN goal), 3 goal not reached "
      "(unreachable or not converged)");
  auto o = std::make_shared<TrackOptions>();
  cmd->add_option("--goal", o->goal, "x,y,z,theta: tool point in the base frame [m] and grasp yaw [rad]")
      ->required();
  cmd->add_option("--duration", o->duration_s, "Trajectory duration [s] (paper: 10)");
  cmd->add_option("--rate", o->rate_hz, "Control rate [Hz] (paper: 200)");
  cmd->add_option("--settle", o->settle_s, "Extra time after the trajectory to converge [s]");
  cmd->add_option("--tool-length", o->tool_length_m, "Flange to fingertip centre [m]");
  cmd->add_option("--delay", o->delay_cycles, "Command delay of the kinematic robot [cycles]");
  cmd->add_option("--noise", o->noise_rad_s, "Joint velocity noise of the kinematic robot [rad/s]");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run_track(*o); });
}

}  // namespace clearbag::cli

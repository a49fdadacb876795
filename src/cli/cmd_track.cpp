// clearbag track: run the PD controller on the kinematic robot. (Owned by the control module.)
//
// Exit codes: 0 goal reached within 1 mm and 0.01 rad; 2 bad input (NaN or malformed goal, flags
// out of range); 3 goal not reached (unreachable: beyond the arm's reach, below the workspace
// floor, or the error did not converge within duration + settle time).
#include <array>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/control/control_config_json.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/track.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/number_text.hpp"
#include "commands.hpp"
#include "system_config.hpp"

namespace clearbag::cli {
namespace {

struct TrackOptions {
  std::string goal;
  double duration_s = 10.0;
  double rate_hz = 200.0;
  double settle_s = 5.0;
  double tool_length_m = clearbag::kDefaultToolLengthM;
  int delay_cycles = 0;
  double noise_rad_s = 0.0;
  bool json = false;
  int sweep = 0;
  bool no_angular_feedforward = false;
  bool sequence = false;
  std::string config_path;
  bool print_config = false;
  // which flags were given (they override the config file)
  CLI::Option *duration_opt = nullptr, *rate_opt = nullptr, *settle_opt = nullptr,
              *tool_opt = nullptr, *delay_opt = nullptr, *noise_opt = nullptr;
  double object_width_m = 0.004;
  unsigned seed = 1;
};

nlohmann::json counts_json(const std::array<int, control::kControlStatusCount>& c) {
  nlohmann::json j;
  for (int s = 0; s < control::kControlStatusCount; ++s)
    j[control::to_string(static_cast<control::ControlStatus>(s))] = c[s];
  return j;
}

void run_sweep(const TrackOptions& o, control::TrackRequest req) {
  const control::ArmModel model(clearbag::sawyer_description(o.tool_length_m));
  const control::TrackSweepResult r =
      control::track_sweep(model, model.q_neutral, req, o.sweep, o.seed);
  nlohmann::json j;
  j["goals"] = r.goals;
  j["reached"] = r.reached;
  j["worst_position_error_m"] = r.worst_position_error_m;
  j["worst_angle_error_rad"] = r.worst_angle_error_rad;
  j["median_position_error_m"] = r.median_position_error_m;
  j["median_angle_error_rad"] = r.median_angle_error_rad;
  j["max_joint_speed_ratio"] = r.max_joint_speed_ratio;
  j["max_tracking_position_error_m"] = r.max_tracking_position_error_m;
  j["max_tracking_angle_error_rad"] = r.max_tracking_angle_error_rad;
  j["status_counts"] = counts_json(r.status_counts);
  j["any_limit_exceeded"] = r.any_limit_exceeded;
  j["any_non_finite_command"] = r.any_non_finite_command;
  j["failures"] = r.failures;
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "sweep of " << r.goals
              << " goals around c = (0.545, 0.086, -0.015) m +- 10 cm, theta in [0, pi), seed "
              << o.seed << "\n"
              << std::setprecision(4) << "  reached               " << r.reached << " / " << r.goals
              << "\n"
              << "  position error        median " << r.median_position_error_m * 1e3
              << " mm, worst " << r.worst_position_error_m * 1e3 << " mm\n"
              << "  angle error           median " << r.median_angle_error_rad << " rad, worst "
              << r.worst_angle_error_rad << " rad\n"
              << "  max |qdot| / limit    " << r.max_joint_speed_ratio << "\n"
              << "  tracking error        worst " << r.max_tracking_position_error_m * 1e3
              << " mm, " << r.max_tracking_angle_error_rad << " rad\n"
              << "  limit exceeded        " << (r.any_limit_exceeded ? "YES" : "no")
              << ", non-finite command " << (r.any_non_finite_command ? "YES" : "no")
              << "\n  status counts        ";
    for (auto it = j["status_counts"].begin(); it != j["status_counts"].end(); ++it)
      std::cout << " " << it.key() << "=" << it.value();
    std::cout << "\n";
    for (size_t i = 0; i < r.failures.size() && i < 10; ++i)
      std::cout << "  " << r.failures[i] << "\n";
    if (r.failures.size() > 10) std::cout << "  ... and " << r.failures.size() - 10 << " more\n";
  }
  if (r.reached != r.goals || r.any_limit_exceeded || r.any_non_finite_command)
    exit_code() = kExitFailure;
}

GraspPose parse_goal(const std::string& text) {
  static constexpr const char* kNames[] = {"x", "y", "z", "theta"};
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    const auto x = parse_finite_number(item);
    if (!x) {
      const std::string which = v.size() < 4 ? std::string("goal ") + kNames[v.size()] + " " : "";
      throw InputError("--goal: " + which + "'" + item +
                       "' is not a finite number (expected x,y,z,theta in m and rad)");
    }
    v.push_back(*x);
  }
  if (v.size() != 4)
    throw InputError("--goal: expected 4 comma-separated values x,y,z,theta, got " +
                     std::to_string(v.size()) + " in '" + text + "'");
  GraspPose g;
  g.p_WG << v[0], v[1], v[2];
  g.theta_rad = v[3];
  return g;
}

// The whole grasp sequence (executor) on the kinematic robot, an object of the given width between
// the fingers once they close.
void run_sequence(const TrackOptions& o, const control::TrackRequest& req,
                  control::ExecutorConfig ec, bool duration_given) {
  if (!(o.object_width_m >= 0.0 && o.object_width_m <= 0.042))
    throw InputError("--object-width: expected [0, 0.042] m, got " +
                     std::to_string(o.object_width_m));
  const control::ArmModel model(clearbag::sawyer_description(o.tool_length_m));
  control::KinematicRobotConfig rc = req.robot;
  rc.period_s = 1.0 / req.rate_hz;
  if (o.object_width_m > 0.0) rc.object_width_m = o.object_width_m;
  control::KinematicRobot robot(model, model.q_neutral, rc);
  if (duration_given) ec.move_duration_s = req.duration_s;
  ec.controller.angular_feedforward = req.controller.angular_feedforward;
  control::GraspExecutor ex(model, ec);
  const control::ExecutionResult r = control::run_grasp(robot, ex, req.goal);
  nlohmann::json j;
  j["success"] = r.success;
  j["final_phase"] = control::to_string(r.final_phase);
  if (!r.success) j["abort_reason"] = r.abort_reason;
  j["duration_s"] = r.duration_s;
  j["max_joint_speed_ratio"] = r.max_joint_speed_ratio;
  j["status_counts"] = counts_json(r.status_counts);
  nlohmann::json log = nlohmann::json::array();
  for (const auto& t : r.transitions)
    log.push_back({{"t_s", t.t_s},
                   {"from", control::to_string(t.from)},
                   {"to", control::to_string(t.to)},
                   {"reason", t.reason}});
  j["transitions"] = log;
  const Eigen::Vector3d p = control::tool_pose(model, robot.q_true()).translation();
  j["p_WE_final_m"] = {p.x(), p.y(), p.z()};
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "grasp sequence on the kinematic robot: " << (r.success ? "done" : "ABORTED")
              << " after " << std::setprecision(4) << r.duration_s << " s\n";
    for (const auto& t : r.transitions)
      std::cout << "  " << std::setw(7) << t.t_s << " s  " << std::setw(9)
                << control::to_string(t.from) << " -> " << std::setw(9) << std::left
                << control::to_string(t.to) << std::right << "  " << t.reason << "\n";
    std::cout << "  max |qdot| / limit " << r.max_joint_speed_ratio << "\n";
  }
  if (!r.success) {
    if (!o.json) std::cerr << "clearbag track: " << r.abort_reason << "\n";
    exit_code() = kExitFailure;
  }
}

void run_track(const TrackOptions& opts) {
  TrackOptions o = opts;
  control::ControlConfig cfg = load_system_config(o.config_path).control;
  if (!o.tool_opt->count()) o.tool_length_m = cfg.cell.tool_length_m;
  if (!o.delay_opt->count()) o.delay_cycles = cfg.kinematic_robot.delay_cycles;
  if (!o.noise_opt->count()) o.noise_rad_s = cfg.kinematic_robot.velocity_noise_rad_s;
  if (!o.rate_opt->count()) o.rate_hz = 1.0 / cfg.kinematic_robot.period_s;
  if (o.print_config) {
    cfg.cell.tool_length_m = o.tool_length_m;
    cfg.kinematic_robot.delay_cycles = o.delay_cycles;
    cfg.kinematic_robot.velocity_noise_rad_s = o.noise_rad_s;
    cfg.kinematic_robot.period_s = cfg.executor.controller.period_s = 1.0 / o.rate_hz;
    std::cout << control::to_json(cfg).dump(2) << "\n";
    return;
  }
  control::TrackRequest req;
  req.controller = cfg.executor.controller;
  req.robot = cfg.kinematic_robot;
  if (o.sweep > 0 && !o.goal.empty()) throw InputError("--goal and --sweep: give one, not both");
  if (o.sweep <= 0 && o.goal.empty())
    throw InputError("--goal: required (or --sweep N, or --print-config)");
  if (o.sweep > 0)
    req.goal.p_WG << 0.545, 0.086, -0.015;  // placeholder, replaced per goal
  else
    req.goal = parse_goal(o.goal);
  req.duration_s = o.duration_s;
  req.rate_hz = o.rate_hz;
  req.settle_s = o.settle_s;
  req.robot.delay_cycles = o.delay_cycles;
  req.robot.velocity_noise_rad_s = o.noise_rad_s;
  req.controller.angular_feedforward = !o.no_angular_feedforward;
  req.validate();  // InputError -> exit 2 before anything is built
  if (!(o.tool_length_m >= 0.0 && o.tool_length_m <= 0.5))
    throw InputError("--tool-length: expected [0, 0.5] m, got " + std::to_string(o.tool_length_m));
  if (o.sweep > 0) return run_sweep(o, req);
  if (o.sequence) return run_sequence(o, req, cfg.executor, o.duration_opt->count() > 0);
  const control::ArmModel model(clearbag::sawyer_description(o.tool_length_m));
  const control::TrackResult r = control::track_goal(model, model.q_neutral, req);

  const nlohmann::json counts = counts_json(r.status_counts);
  if (o.json) {
    nlohmann::json j;
    j["reached"] = r.reached;
    if (!r.reached) j["failure"] = r.failure;
    j["final_position_error_m"] = r.final_position_error_m;
    j["final_angle_error_rad"] = r.final_angle_error_rad;
    j["max_joint_speed_ratio"] = r.max_joint_speed_ratio;
    j["max_tracking_position_error_m"] = r.max_tracking_position_error_m;
    j["max_tracking_angle_error_rad"] = r.max_tracking_angle_error_rad;
    j["max_abs_qdot_rad_s"] =
        std::vector<double>(r.max_abs_qdot_rad_s.data(), r.max_abs_qdot_rad_s.data() + kArmDof);
    j["velocity_limits_rad_s"] = std::vector<double>(r.velocity_limits_rad_s.data(),
                                                     r.velocity_limits_rad_s.data() + kArmDof);
    j["status_counts"] = counts;
    j["steps"] = r.steps;
    j["time_s"] = r.time_s;
    const Eigen::Vector3d p = r.X_WE_final.translation(), g = r.X_WE_goal.translation();
    j["p_WE_final_m"] = {p.x(), p.y(), p.z()};
    j["p_WE_goal_m"] = {g.x(), g.y(), g.z()};
    j["q_final_rad"] = std::vector<double>(r.q_final_rad.data(), r.q_final_rad.data() + kArmDof);
    std::cout << j.dump() << "\n";
  } else {
    std::cout << (r.reached ? "reached" : "NOT reached") << " after " << r.time_s << " s ("
              << r.steps << " steps at " << o.rate_hz << " Hz)\n";
    if (!r.reached) std::cout << "  " << r.failure << "\n";
    std::cout << std::setprecision(4) << "  final position error  "
              << r.final_position_error_m * 1e3 << " mm\n  final angle error     "
              << r.final_angle_error_rad << " rad\n"
              << "  max |qdot| / limit    " << r.max_joint_speed_ratio
              << "\n  tracking error        worst " << r.max_tracking_position_error_m * 1e3
              << " mm, " << r.max_tracking_angle_error_rad << " rad\n  status counts        ";
    for (auto it = counts.begin(); it != counts.end(); ++it)
      std::cout << " " << it.key() << "=" << it.value();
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
  cmd->add_option("--goal", o->goal,
                  "x,y,z,theta: tool point in the base frame [m] and grasp yaw [rad]");
  cmd->add_option("--sweep", o->sweep,
                  "Instead of --goal: N random goals over the paper's workspace (c +- 10 cm, theta "
                  "in [0, pi))");
  cmd->add_option("--seed", o->seed, "Seed of --sweep");
  o->duration_opt =
      cmd->add_option("--duration", o->duration_s, "Trajectory duration [s] (paper: 10)");
  o->rate_opt = cmd->add_option("--rate", o->rate_hz, "Control rate [Hz] (paper: 200)");
  o->settle_opt =
      cmd->add_option("--settle", o->settle_s, "Extra time after the trajectory to converge [s]");
  o->tool_opt =
      cmd->add_option("--tool-length", o->tool_length_m, "Flange to fingertip centre [m]");
  o->delay_opt =
      cmd->add_option("--delay", o->delay_cycles, "Command delay of the kinematic robot [cycles]");
  o->noise_opt = cmd->add_option("--noise", o->noise_rad_s,
                                 "Joint velocity noise of the kinematic robot [rad/s]");
  add_config_option(cmd, o->config_path);
  cmd->add_flag("--print-config", o->print_config,
                "Print the effective control sections of the configuration as JSON and exit");
  cmd->add_flag("--no-angular-feedforward", o->no_angular_feedforward,
                "Zero the angular feed-forward, as the original code did (for comparison)");
  cmd->add_flag(
      "--sequence", o->sequence,
      "Run the whole grasp sequence (open, pre-grasp, descend, close, lift, hold) with --goal as "
      "the grasp; --duration sets the first move");
  cmd->add_option("--object-width", o->object_width_m,
                  "With --sequence: width of the object between the fingers [m] (0 = nothing)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run_track(*o); });
}

}  // namespace clearbag::cli

// One closed-loop trial in the MuJoCo world, in the `full` or the `pinch` fidelity: the grasp
// pipeline on the simulated camera and arm, judged by ground truth.
#include "clearbag/trials/sim_trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/contacts.hpp"
#include "clearbag/sim/mujoco_robot.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/pinch.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void SimTrialConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("SimTrialConfig." + what); };
  world.validate();
  loop.validate();
  if (pinch_renders < 1 || pinch_renders > 64)
    bad("pinch_renders: expected 1..64, got " + std::to_string(pinch_renders));
  sensor_noise.validate();
  if (!(pinch_move_s > 0) || !std::isfinite(pinch_move_s)) bad("pinch_move_s: expected > 0 s");
  if (!(full_render_period_s >= 0) || !std::isfinite(full_render_period_s))
    bad("full_render_period_s: expected >= 0 s");
  if (!(lifted_height_m > 0) || !std::isfinite(lifted_height_m))
    bad("lifted_height_m: expected > 0 m");
  if (!(collision.arm_table_force_n >= 0) || !std::isfinite(collision.arm_table_force_n))
    bad("collision.arm_table_force_n: expected a finite value >= 0 N");
  if (!(collision.pad_table_force_n >= 0) || !std::isfinite(collision.pad_table_force_n))
    bad("collision.pad_table_force_n: expected a finite value >= 0 N");
}

sim::SimCameraConfig SimTrialConfig::camera_config() const {
  sim::SimCameraConfig c;
  c.render_period_s = full_render_period_s;
  c.settled_renders = pinch_renders;
  c.frame_rate_hz = loop.frame_rate_hz;
  c.noise = sensor_noise;
  return c;
}

namespace {

std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

std::mutex& prepare_mutex(const std::string& key) {
  static std::mutex guard;
  static std::map<std::string, std::unique_ptr<std::mutex>> locks;
  std::lock_guard<std::mutex> lock(guard);
  auto& m = locks[key];
  if (!m) m = std::make_unique<std::mutex>();
  return *m;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out << j.dump(2) << "\n";
}

const control::ArmModel& sawyer_model() {
  static const control::ArmModel model(clearbag::sawyer_description());
  return model;
}

// Ground truth: how far (in the table plane) the grasp point is from the seal (the border ring),
// the distance to the ring's polyline through its particles; nullopt without a ring.
std::optional<double> seal_distance_m(const sim::World& world, const GraspPose& grasp) {
  const std::vector<int> ring = world.bag_layout().border_ring();
  if (ring.empty()) return std::nullopt;
  const Eigen::Vector2d g = grasp.p_WG.head<2>();
  double seal_m = 1e9;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Eigen::Vector2d a = world.film_position_W(ring[k]).head<2>();
    const Eigen::Vector2d b = world.film_position_W(ring[(k + 1) % ring.size()]).head<2>();
    const double len2 = (b - a).squaredNorm();
    const double t = len2 > 0 ? std::clamp((g - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
    seal_m = std::min(seal_m, (a + t * (b - a) - g).norm());
  }
  return seal_m;
}

// The arm at the pre-grasp by inverse kinematics, with the yaw the executor would choose; false
// when no solution within the joint limits exists.
bool place_at_pregrasp(sim::World& world, const GraspPose& grasp, const control::ExecutorConfig& ex,
                       nlohmann::json& det) {
  const control::ArmModel& model = sawyer_model();
  const JointVector q0 = world.robot().q_neutral;
  const Eigen::Isometry3d X_WE0 = control::tool_pose(model, q0);
  Eigen::Isometry3d X_pre = Eigen::Isometry3d::Identity();
  X_pre.linear() =
      ex.turn_before_carrying
          ? control::top_down_rotation_for_carry(grasp.theta_rad, ex.lift_theta_rad, X_WE0.linear(),
                                                 q0[6], model.lower_rad[6], model.upper_rad[6])
          : control::top_down_rotation_within_wrist_range(grasp.theta_rad, X_WE0.linear(), q0[6],
                                                          model.lower_rad[6], model.upper_rad[6]);
  X_pre.translation() = grasp.p_WG + Eigen::Vector3d(0, 0, ex.pregrasp_height_m);
  const auto ik0 = Clock::now();
  const auto q_pre = sim::solve_ik(world, X_pre, q0);
  det["ik_wall_s"] = seconds_since(ik0);
  if (!q_pre) return false;
  world.set_arm_configuration(*q_pre);
  return true;
}

// Ground truth while the executor runs: contacts with the table, the film at the lift's start,
// and an optional profile per executor phase. Reads the world; never changes it.
class GroundTruthObserver {
 public:
  GroundTruthObserver(sim::World& world, const SimTrialConfig& config, const CycleObserver& next)
      : world_(world),
        config_(config),
        next_(next),
        contact_geoms_(sim::robot_contact_geoms(world.model())) {
    last_cpu_ = thread_cpu_s();
    if (config_.profile_steps) world_.set_step_profiling(true);
  }

  void operator()(const control::ExecutorCommand& cmd, const JointState& s) {
    if (config_.profile_steps) {
      const double cpu = thread_cpu_s();
      auto& slot = profile_[control::to_string(cmd.phase)];
      slot.first += world_.take_step_stats();
      slot.second += cpu - last_cpu_;
      last_cpu_ = cpu;
    }
    if (!held_at_lift && cmd.phase == control::ExecutorPhase::kLift)
      held_at_lift = world_.capture().captured;
    const sim::RobotContacts c =
        sim::robot_table_contacts(world_.model(), world_.data(), contact_geoms_);
    max_arm_table_contacts_ = std::max(max_arm_table_contacts_, c.arm_table_contacts);
    max_pad_table_force_n_ = std::max(max_pad_table_force_n_, c.pad_table_force_n);
    if (!collision && sim::is_collision(c, config_.collision))
      collision = nlohmann::json{{"t_s", world_.time_s()},
                                 {"phase", control::to_string(cmd.phase)},
                                 {"arm_table_contacts", c.arm_table_contacts},
                                 {"arm_table_force_n", c.arm_table_force_n},
                                 {"pad_table_force_n", c.pad_table_force_n}};
    if (next_) next_(cmd, s);
  }

  void record(nlohmann::json& det) {
    if (config_.profile_steps) {
      world_.set_step_profiling(false);
      det["step_profile"] = profile_json();
    }
    det["max_arm_table_contacts"] = max_arm_table_contacts_;
    det["max_pad_table_force_n"] = max_pad_table_force_n_;
    if (collision) det["collision"] = *collision;
  }

  std::optional<bool> held_at_lift;
  std::optional<nlohmann::json> collision;

 private:
  nlohmann::json profile_json() const {
    const sim::World& world = world_;
    nlohmann::json p = nlohmann::json::object();
    for (const auto& [phase, v] : profile_) {
      const sim::StepStats& st = v.first;
      const double n = std::max<long>(st.steps, 1);
      p[phase] = {{"steps", st.steps},
                  {"sim_s", st.steps * world.timestep_s()},
                  {"cpu_s", v.second},
                  {"step_s", st.step_s},
                  {"world_own_s", st.capture_s},
                  {"mj_position_s", st.timer_s[mjTIMER_POSITION]},
                  {"mj_kinematics_s", st.timer_s[mjTIMER_POS_KINEMATICS]},
                  {"mj_inertia_s", st.timer_s[mjTIMER_POS_INERTIA]},
                  {"mj_collision_s", st.timer_s[mjTIMER_POS_COLLISION]},
                  {"mj_make_s", st.timer_s[mjTIMER_POS_MAKE]},
                  {"mj_project_s", st.timer_s[mjTIMER_POS_PROJECT]},
                  {"mj_velocity_s", st.timer_s[mjTIMER_VELOCITY]},
                  {"mj_actuation_s", st.timer_s[mjTIMER_ACTUATION]},
                  {"mj_acceleration_s", st.timer_s[mjTIMER_ACCELERATION]},
                  {"mj_constraint_s", st.timer_s[mjTIMER_CONSTRAINT]},
                  {"mean_ncon", st.ncon / n},
                  {"mean_nefc", st.nefc / n},
                  {"mean_solver_iter", st.solver_iter / n},
                  {"max_ncon", st.max_ncon},
                  {"max_nefc", st.max_nefc},
                  {"max_solver_iter", st.max_solver_iter}};
    }
    return p;
  }

  sim::World& world_;
  const SimTrialConfig& config_;
  const CycleObserver& next_;
  const sim::RobotContactGeoms contact_geoms_;  // once, not per cycle
  int max_arm_table_contacts_ = 0;
  double max_pad_table_force_n_ = 0.0;
  std::map<std::string, std::pair<sim::StepStats, double>>
      profile_;  // phase -> (steps, thread CPU s)
  double last_cpu_ = 0.0;
};

nlohmann::json transitions_json(const std::vector<control::PhaseTransition>& transitions) {
  nlohmann::json log = nlohmann::json::array();
  for (const auto& tr : transitions)
    log.push_back({{"t_s", tr.t_s},
                   {"from", control::to_string(tr.from)},
                   {"to", control::to_string(tr.to)},
                   {"reason", tr.reason}});
  return log;
}

// The record of an execution and its ground-truth outcome.
void judge(const sim::World& world, const SimTrialConfig& config,
           const control::ExecutionResult& result, const GroundTruthObserver& truth_obs,
           SimGraspResult& g) {
  nlohmann::json& det = g.details;
  det["execute_sim_s"] = result.duration_s;
  det["transitions"] = transitions_json(result.transitions);
  if (!result.abort_reason.empty()) det["abort_reason"] = result.abort_reason;
  if (result.abort != control::AbortReason::kNone) det["abort"] = control::to_string(result.abort);
  det["max_joint_speed_ratio"] = result.max_joint_speed_ratio;
  TrialEvidence ev = evidence_from_execution(result);
  det["joint_limit_cycles"] = ev.joint_limit_cycles;

  const auto& cap = world.capture();
  const sim::GraspOutcome truth = sim::classify_outcome(world, config.lifted_height_m);
  det["ground_truth"] = sim::to_string(truth);
  det["ridge_height_m"] = cap.max_ridge_height_m;
  det["n_caught"] = cap.n_caught;
  det["n_slipped"] = cap.n_slipped;
  const sim::FilmHeightStats film = world.film_heights(config.lifted_height_m);
  det["lifted_fraction"] = film.fraction_above_lift;
  det["film_median_height_m"] = film.median_m;  // as the ROS sim node's TrialOutcome.lift_height_m
  det["ball_between_pads"] = world.ball_between_pads();  // a success may hold the bag by the ball
  det["peak_speed"] =
      world.status().peak_speed;  // how close the run came to SimConfig::max_speed_m_s
  det["peak_speed_dof"] = world.status().peak_speed_dof;
  ev.unstable = world.status().unstable;
  if (ev.unstable) det["unstable_reason"] = world.status().reason;
  ev.collision = truth_obs.collision.has_value();
  ev.film_caught_at_close = cap.decided && cap.n_caught > 0;
  ev.film_held_at_lift = truth_obs.held_at_lift;
  ev.lifted_and_held = truth == sim::GraspOutcome::kSuccess;
  ev.ball_only = truth == sim::GraspOutcome::kBallOnly;
  g.failure = classify_failure(ev);
  g.execution = result;
}

// The execution half: the pipeline (decided or started with its grasp) on the simulated arm.
SimGraspResult run_execution(sim::World& world, pipeline::GraspPipeline& p, const GraspPose& grasp,
                             const SimTrialConfig& config, bool at_pregrasp,
                             const CycleObserver& observer) {
  SimGraspResult g;
  nlohmann::json& det = g.details;
  det["landed_on"] = sim::to_string(world.classify_point(grasp.p_WG));
  if (const auto seal = seal_distance_m(world, grasp)) det["seal_distance_m"] = *seal;
  if (at_pregrasp && !place_at_pregrasp(world, grasp, p.config().executor, det)) {
    g.failure = FailureMode::kJointLimit;
    det["abort_reason"] =
        "no inverse-kinematics solution for the pre-grasp within the joint limits";
    return g;
  }
  sim::MujocoRobot robot(world, 0.005);
  GroundTruthObserver truth(world, config, observer);
  pipeline::PipelineObservers obs;
  obs.execute_cycle = [&](const control::ExecutorCommand& cmd, const JointState& s) {
    truth(cmd, s);
  };
  const pipeline::PipelineOutcome& out =
      pipeline::run_pipeline(p, robot, nullptr, nullptr, obs, /*restart=*/false);
  truth.record(det);
  judge(world, config, out.execution, truth, g);
  return g;
}

}  // namespace

std::string kinematic_dry_run(const sim::World& world, const GraspPose& grasp,
                              const SimTrialConfig& config) {
  const pipeline::ReachabilityTry r =
      pipeline::dry_run(sawyer_model(), config.loop, world.robot().q_neutral, grasp);
  if (r.abort == control::AbortReason::kNone) return "";
  return r.message.empty() ? std::string("not done") : r.message;
}

SimGraspResult execute_sim_grasp(sim::World& world, const GraspPose& grasp,
                                 const SimTrialConfig& config_in, bool at_pregrasp,
                                 const CycleObserver& observer) {
  SimTrialConfig config = config_in;
  if (at_pregrasp) config.loop.executor.move_duration_s = config.pinch_move_s;
  config.loop.validate();
  pipeline::GraspPipeline p(sawyer_model(), config.loop);
  p.start_with_grasp(grasp, world.time_s());
  return run_execution(world, p, grasp, config, at_pregrasp, observer);
}

namespace {

// The world and its settled bag; false (and the reason in det) when the bag went unstable.
bool prepare_world(sim::World& world, const TrialSpec& spec, const SimTrialConfig& config,
                   nlohmann::json& det) {
  auto t = Clock::now();
  bool settled = false;
  {
    // One worker settles a seed; others wait and then load it from the cache.
    std::lock_guard<std::mutex> lock(
        prepare_mutex(std::string(to_string(spec.bag)) + "/" + std::to_string(spec.seed)));
    try {
      settled = world.prepare(config.cache_dir);
    } catch (const InputError& e) {  // a damaged cache file: settle afresh, without the cache
      det["cache_error"] = e.what();
      settled = world.prepare("");
    }
  }
  if (!settled) {
    det["unstable_reason"] = "while settling the bag: " + world.status().reason;
    return false;
  }
  // Fresh and cached states step identically from here (restore resets the solver's warm start).
  world.restore_state(world.save_state());
  det["prepare_wall_s"] = seconds_since(t);
  // Loaded from the cache when the world spent no time settling (World::last_prepare_wall_s).
  det["settled_from_cache"] = !config.cache_dir.empty() && world.last_prepare_wall_s() == 0.0;
  det["ball_inside_bag"] = world.ball_inside_bag();
  return true;
}

void record_perception(const PerceptionResult& perception, double render_wall_s,
                       nlohmann::json& det) {
  det["render_wall_s"] = render_wall_s;
  det["planner_wall_s"] = perception.planner_wall_s;
  det["frames"] = perception.frames;
  det["frames_with_grasp"] = perception.frames_with_grasp;
  det["no_grasp_reasons"] = perception.no_grasp_reasons;
}

void record_choice(const pipeline::Choice& choice, const control::DenoiseDecision& decision,
                   bool enabled, nlohmann::json& det) {
  if (enabled) {
    nlohmann::json tried = nlohmann::json::array();
    for (std::size_t i = 0; i < choice.tried.size(); ++i) {
      const pipeline::ReachabilityTry& t = choice.tried[i];
      nlohmann::json j = {{"cluster_size", t.cluster_size}};
      if (i > 0) {
        j["p_WG"] = {t.grasp.p_WG.x(), t.grasp.p_WG.y(), t.grasp.p_WG.z()};
        j["theta"] = t.grasp.theta_rad;
      }
      j["result"] = t.abort == control::AbortReason::kNone ? std::string("ok") : t.message;
      tried.push_back(j);
    }
    det["reachability"] = {
        {"tried", tried}, {"replaced", choice.replaced}, {"wall_s", choice.wall_s}};
  }
  det["decision"] = {{"early", decision.early},
                     {"cluster_size", decision.cluster.size},
                     {"cluster_share", decision.cluster.share},
                     {"position_spread_m", decision.cluster.position_spread_m},
                     {"theta_spread_rad", decision.cluster.theta_spread_rad},
                     {"window_size", decision.window_size}};
}

}  // namespace

TrialOutcome run_sim_trial(const TrialSpec& spec, const SimTrialConfig& config_in,
                           const PlannerFactory& planners, const TrialRecording& rec) {
  const auto wall0 = Clock::now();
  SimTrialConfig config = config_in;
  config.world.bag = spec.bag == Bag::kFlat ? sim::BagState::kFlat : sim::BagState::kCrumpled;
  config.world.tips =
      spec.tips == Tips::kRubber ? sim::TipMaterial::kRubber : sim::TipMaterial::kTape;
  config.world.seed = spec.seed;
  const bool pinch = spec.fidelity == Fidelity::kPinch;
  if (pinch) config.loop.executor.move_duration_s = config.pinch_move_s;
  config.validate();

  TrialOutcome o;
  o.spec = spec;
  nlohmann::json& det = o.details;
  const bool recording = !rec.dir.empty();
  if (recording) fs::create_directories(rec.dir);
  const double cpu0 = thread_cpu_s();
  auto finish = [&]() -> TrialOutcome {
    o.success = o.failure == FailureMode::kNone;
    o.wall_time_s = seconds_since(wall0);
    // This thread's CPU time: what the trial cost one core, whatever else ran beside it (the
    // renderer's own threads not included).
    det["cpu_s"] = thread_cpu_s() - cpu0;
    if (recording) write_json((fs::path(rec.dir) / "outcome.json").string(), to_json(o));
    return o;
  };

  auto t = Clock::now();
  double c = thread_cpu_s();
  sim::World world(config.world);
  det["model_wall_s"] = seconds_since(t);
  det["model_cpu_s"] = thread_cpu_s() - c;
  if (!prepare_world(world, spec, config, det)) {
    o.failure = FailureMode::kUnstable;
    return finish();
  }

  // Perception: the pipeline on the simulated camera. Renderers are made and destroyed under one
  // lock: every Renderer opens and, when destroyed, terminates the process's one EGL display,
  // which would pull it from under another worker's renderer. Rendering is a small part of a pinch
  // trial, so the lock costs little.
  std::unique_ptr<GraspPlanner> planner = planners(spec.planner);
  pipeline::GraspPipeline p(sawyer_model(), config.loop);
  sim::MujocoRobot robot(world, 0.005);  // the clock while the camera streams (full)
  std::unique_lock<std::mutex> render_lock(render_mutex());
  std::optional<sim::Renderer> renderer;
  renderer.emplace(world);
  t = Clock::now();
  c = thread_cpu_s();
  double render_wall_s = 0.0;
  {
    const auto mode = pinch ? sim::SimCamera::Mode::kSettled : sim::SimCamera::Mode::kLive;
    sim::SimCamera camera(mode, world, *renderer, config.camera_config(), spec.seed);
    if (pinch) {
      if (!recording) {
        renderer.reset();
        render_lock.unlock();
      }
      pipeline::perceive_without_robot(p, camera, *planner);
    } else {
      pipeline::run_pipeline(p, robot, &camera, planner.get(), {}, true,
                             pipeline::RunUntil::kDecided);
    }
    render_wall_s = camera.render_wall_s();
  }
  if (!recording && renderer) {
    renderer.reset();
    render_lock.unlock();
  }
  const PerceptionResult& perception = p.perception();
  det["perceive_wall_s"] = seconds_since(t);
  det["perceive_cpu_s"] = thread_cpu_s() - c;
  record_perception(perception, render_wall_s, det);
  if (recording) write_perception_images(rec.dir, *planner, perception);
  if (world.status().unstable) {
    o.failure = FailureMode::kUnstable;
    det["unstable_reason"] = world.status().reason;
    return finish();
  }
  if (!perception.decision) {
    o.failure = FailureMode::kNoGraspFound;
    return finish();
  }

  // The choice: dry runs from where the arm is (full: held at rest; pinch: at rest before the
  // inverse kinematics places it at the pre-grasp).
  const pipeline::Choice& choice =
      p.choose(pinch ? world.robot().q_neutral : robot.read_state().q_rad);
  const GraspPose grasp = choice.grasp;
  record_choice(choice, *perception.decision, config.loop.reachability.enabled, det);
  o.grasp = grasp;
  o.decide_time_s = perception.decide_time_s;
  o.landed_on = sim::to_string(world.classify_point(grasp.p_WG));

  // Execution.
  std::optional<StripRecorder> strip;
  CycleObserver recorder;
  if (recording) {
    strip.emplace(world, *renderer, rec, spec.seed);
    recorder = [&](const control::ExecutorCommand& cmd, const JointState& s) { (*strip)(cmd, s); };
  }
  t = Clock::now();
  c = thread_cpu_s();
  const SimGraspResult g = run_execution(world, p, grasp, config, pinch, recorder);
  det.update(g.details);
  det["execute_wall_s"] = seconds_since(t) - (strip ? strip->wall_s() : 0.0);
  det["execute_cpu_s"] = thread_cpu_s() - c;
  o.failure = g.failure;
  if (strip) strip->write();
  return finish();
}

TrialFunction make_sim_trial_function(const SimTrialConfig& config, PlannerFactory planners) {
  config.validate();
  return [config, planners = std::move(planners)](const TrialSpec& spec) {
    return run_sim_trial(spec, config, planners);
  };
}

}  // namespace clearbag::trials

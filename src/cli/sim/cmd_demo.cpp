// clearbag demo: the README's main job. One closed-loop trial on a crumpled bag with tape tips and
// the planner with the best measured rate on tape (border, docs/trials.md) in
// the simulated world (fidelity full: camera stream at 30 Hz of sim time -> planner -> de-noiser ->
// executor with the PD controller at 200 Hz on the simulated arm), recorded into out/demo/.
// If the simulator cannot render here, the same closed loop runs on the kinematic robot with
// synthetic frames, and the output says so.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/trials/closed_loop.hpp"
#include "clearbag/trials/sim_trial.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/overlay.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "commands.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

using planners::make_planner;
using planners::PlannerOptions;

namespace {

namespace fs = std::filesystem;

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string phases_of(const nlohmann::json& log) {
  std::string s;
  for (const auto& t : log) s += (s.empty() ? "" : " -> ") + t["to"].get<std::string>();
  return s;
}

// The fallback: the same perceive/execute on the kinematic robot and a synthetic frame.
int kinematic_demo(const std::string& out_dir, const PlannerOptions& po, const SystemConfig& config,
                   const std::string& why) {
  const std::string& planner_name = po.name;
  fs::create_directories(out_dir);
  vision::SyntheticScene scene;
  scene.creases = {vision::SyntheticCrease{{820.0, 300.0}, 0.6, 220.0, 7.0, 0.03}};
  RgbdFrame frame = vision::draw_synthetic_frame(scene);
  frame.camera_model =
      std::make_shared<ScaleShiftCameraModel>(ScaleShiftCameraModel::paper_full_frame());
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobotConfig rc = config.control.kinematic_robot;
  rc.object_width_m = 0.004;
  control::KinematicRobot robot(model, model.q_neutral, rc);
  trials::FunctionCamera camera([&] { return robot.time_s(); }, [&](double) { return frame; },
                                "synthetic");
  auto planner = make_planner(po);
  // The one grasp pipeline, as on every robot: perceive, choose, execute.
  pipeline::GraspPipeline pipe(model, config.pipeline_config());
  pipeline::run_pipeline(pipe, robot, &camera, planner.get());
  const auto& p = pipe.perception();
  cv::imwrite(out_dir + "/frame.png", frame.color_bgr);
  cv::imwrite(out_dir + "/overlay.png",
              vision::draw_proposals_overlay(frame.color_bgr, p.last_plan, 90.0));
  cv::imwrite(out_dir + "/clusters.png", trials::draw_clusters_plot(p));
  nlohmann::json j = {{"simulated_physics", false},
                      {"robot", "kinematic"},
                      {"frames", "synthetic"},
                      {"why", why},
                      {"planner", planner_name}};
  if (!p.decision) {
    j["outcome"] = "no_grasp_found";
    std::ofstream(out_dir + "/outcome.json") << j.dump(2) << "\n";
    std::cout << "clearbag demo: NOT the simulator (" << why
              << "): the closed loop on the kinematic robot with a "
              << "synthetic frame found no grasp. Wrote " << out_dir << "/\n";
    return kExitNoGrasp;
  }
  const auto& r = pipe.outcome().execution;
  j["outcome"] = r.success ? "executor done" : r.abort_reason;
  j["decide_time_s"] = p.decide_time_s;
  std::ofstream(out_dir + "/outcome.json") << j.dump(2) << "\n";
  std::cout << "clearbag demo: NOTE: the simulated world could not be used here (" << why
            << "), so this demo ran the same closed loop on the kinematic robot with synthetic "
               "frames: no bag "
            << "physics, the outcome is only the executor's judgement. De-noiser decided after "
            << fmt("%.2f", p.decide_time_s) << " s; executor "
            << (r.success ? "done" : "aborted: " + r.abort_reason) << ". Wrote " << out_dir
            << "/ (frame.png, overlay.png, clusters.png, outcome.json).\n";
  return r.success ? kExitOk : kExitFailure;
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo",
                                 "One closed-loop trial in the simulated world: crumpled bag, tape "
                                 "tips, the best planner, fidelity "
                                 "full; writes out/demo/ (frame, overlay, clusters plot, grasp "
                                 "strip and video, outcome.json)");
  struct Opts {
    std::string out = "out/demo", planner = "border", tips = "tape", bag = "crumpled",
                fidelity = "full", cache = "out/sim_cache", config;
    std::uint64_t seed = 3;
    double strip_period_s = 1.5;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--out", o->out, "Output folder (default out/demo)");
  add_config_option(cmd, o->config);
  cmd->add_option(
      "--planner", o->planner,
      "Planner (default border: the best measured rate on tape tips, see docs/trials.md)");
  cmd->add_option("--seed", o->seed, "Seed of the bag state and sensor noise");
  cmd->add_option("--tips", o->tips, "rubber or tape")->check(CLI::IsMember({"rubber", "tape"}));
  cmd->add_option("--bag", o->bag, "flat or crumpled")->check(CLI::IsMember({"flat", "crumpled"}));
  cmd->add_option("--fidelity", o->fidelity, "full (default) or pinch")
      ->check(CLI::IsMember({"full", "pinch"}));
  cmd->add_option("--cache", o->cache,
                  "Folder for settled bag states (default out/sim_cache; '' settles afresh)");
  cmd->add_option("--strip-period", o->strip_period_s,
                  "Sim seconds between frames of the grasp strip")
      ->check(CLI::Range(0.1, 100.0));
  cmd->callback([o] {
    const auto t0 = std::chrono::steady_clock::now();
    const SystemConfig system = load_system_config(o->config);
    trials::SimTrialConfig config = system.sim_trial_config();
    config.cache_dir = o->cache;
    trials::TrialRecording rec;
    rec.dir = o->out;
    rec.strip_period_s = o->strip_period_s;
    const trials::TrialSpec spec{o->planner, trials::parse_tips(o->tips, "--tips"),
                                 trials::parse_bag(o->bag, "--bag"), o->seed,
                                 trials::parse_fidelity(o->fidelity, "--fidelity")};
    PlannerOptions po;
    po.name = o->planner;
    if (!o->config.empty()) po.settings = system.planner_settings();
    const trials::PlannerFactory planners = [po](const std::string& name) {
      PlannerOptions p = po;
      p.name = name;
      return make_planner(p);
    };
    planners(o->planner);  // unknown name: InputError before any simulation
    trials::TrialOutcome out;
    try {
      fs::create_directories(o->out);
      out = trials::run_sim_trial(spec, config, planners, rec);
    } catch (const std::runtime_error& e) {
      exit_code() = kinematic_demo(o->out, po, system, e.what());
      return;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& d = out.details;
    std::string s = "clearbag demo (simulated: MuJoCo world, fidelity " + o->fidelity + "): a " +
                    o->bag + " bag (seed " + std::to_string(o->seed) + "), " + o->tips +
                    " fingertips, planner " + o->planner + ". ";
    s += "The camera streamed " + std::to_string(d.value("frames", 0)) +
         " frames at 30 Hz of sim time (" + std::to_string(d.value("frames_with_grasp", 0)) +
         " with a grasp); ";
    if (out.grasp) {
      s += "the de-noiser decided after " + fmt("%.2f", out.decide_time_s) + " s" +
           (d.contains("decision") && d["decision"].value("early", false) ? " (early decision)"
                                                                          : "") +
           " on a grasp at (" + fmt("%.3f", out.grasp->p_WG.x()) + ", " +
           fmt("%.3f", out.grasp->p_WG.y()) + ") m, yaw " +
           fmt("%.0f", out.grasp->theta_rad * 180 / M_PI) + " deg, which by ground truth lies on " +
           (out.landed_on == "off_bag" ? std::string("no part of the bag")
                                       : "the " + out.landed_on) +
           ". ";
      if (d.contains("transitions")) s += "The executor ran " + phases_of(d["transitions"]) + "; ";
      s += std::string("outcome: ") +
           (out.success ? "SUCCESS, the bag was lifted to (0.6, 0.2, 0.5) m and held 2 s"
                        : std::string("failure (") + trials::to_string(out.failure) + ")");
      if (d.contains("n_caught"))
        s += ", " + std::to_string(d["n_caught"].get<int>()) +
             " film particles caught at the closure";
      s += ". ";
    } else {
      s += std::string("no grasp was executed (") + trials::to_string(out.failure) + "). ";
    }
    s += "Wall time " + fmt("%.0f", wall) + " s. Wrote " + o->out +
         "/: frame.png, overlay.png, clusters.png, strip.png, grasp.avi, outcome.json.";
    std::cout << s << "\n";
    exit_code() = out.success                                         ? kExitOk
                  : out.failure == trials::FailureMode::kNoGraspFound ? kExitNoGrasp
                                                                      : kExitFailure;
  });
}

}  // namespace clearbag::cli

// clearbag sim (trials, sweeps, frames, data sets) and clearbag lab (the simulation's research and
// calibration commands: calibrate, pinch, realism, choices, aims), kept apart so that the user's
// commands come first in `clearbag --help`.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/calibration.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

namespace {

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

void add_calibrate(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "calibrate",
      "Scripted pinches at flat/crease/edge/ball spots x tips x seeds: the success table");
  struct Opts {
    int seeds = 20;
    std::uint64_t first_seed = 0;
    std::string spots = "flat,crease,edge,ball", tips = "rubber,tape", cache = "out/sim_cache";
    bool json = false;
    std::string out;
    bool no_face_seal = false;
    int drag_fold = -1;
    bool verbose = false;
    WorldOptions world;
    double lift_duration_s = -1;
    double max_angular_speed_rad_s = -1;
    bool turn_before_carrying = sim::PinchScript{}.turn_before_carrying;
    std::string config;  ///< --config: the system configuration file (its sim section)
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--seeds", o->seeds, "Pinches per spot and tips (default 20)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--first-seed", o->first_seed, "First seed (default 0)");
  cmd->add_option("--spots", o->spots, "Comma-separated spots: flat, crease, edge, ball");
  cmd->add_option("--tips", o->tips, "Comma-separated tips: rubber, tape");
  cmd->add_option("--cache", o->cache, "Folder for settled bag states ('' = no cache)");
  cmd->add_flag("--json", o->json, "Print one JSON record per spot and tips");
  cmd->add_flag("--verbose", o->verbose,
                "One line per pinch on stderr (seed, cell, outcome, ridge, reason)");
  cmd->add_flag(
      "--no-face-seal", o->no_face_seal,
      "Pad faces do not push the seal bead (CaptureParams::faces_push_seal off; for comparison)");
  cmd->add_option(
      "--drag-fold", o->drag_fold,
      "1/0: CaptureParams::drag_fold on/off (default: the field's default; for comparison)");
  add_world_options(cmd, o->world, kAllWorldOptions);
  add_config_option(cmd, o->config);
  cmd->add_option(
         "--lift-duration-s", o->lift_duration_s,
         "PinchScript::lift_duration_s (default: the trials' executor's, 5.5 s; for comparison)")
      ->check(CLI::Range(0.5, 60.0));
  cmd->add_option("--max-angular-speed", o->max_angular_speed_rad_s,
                  "PinchScript::max_angular_speed_rad_s: the lift's peak yaw rate (default the "
                  "executor's, 0.45 rad/s; "
                  "for comparison)")
      ->check(CLI::Range(0.05, 2.0));
  cmd->add_flag("--turn-before-carrying,!--no-turn-before-carrying", o->turn_before_carrying,
                "PinchScript::turn_before_carrying: the grasp's half turn that leaves the lift at "
                "most a quarter turn "
                "(default on, as the executor's; for comparison)");
  cmd->add_option(
      "--out", o->out,
      "Also write the JSON table to this file after every seed (partial results of a long run)");
  cmd->callback([o] {
    sim::CalibrationOptions opt;
    opt.base = load_world_config(o->config);
    opt.seeds = o->seeds;
    opt.first_seed = o->first_seed;
    opt.cache_dir = o->cache;
    opt.spots.clear();
    for (const auto& s : split_csv(o->spots)) opt.spots.push_back(sim::parse_pinch_spot(s));
    opt.tips.clear();
    for (const auto& t : split_csv(o->tips)) opt.tips.push_back(sim::parse_tip_material(t));
    opt.base.capture.faces_push_seal = !o->no_face_seal;
    if (o->drag_fold >= 0) opt.base.capture.drag_fold = o->drag_fold != 0;
    apply_world_options(o->world, opt.base);
    if (o->lift_duration_s > 0) opt.script.lift_duration_s = o->lift_duration_s;
    if (o->max_angular_speed_rad_s > 0)
      opt.script.max_angular_speed_rad_s = o->max_angular_speed_rad_s;
    opt.script.turn_before_carrying = o->turn_before_carrying;
    auto to_json = [&](const std::vector<sim::CalibrationCell>& cells, int seeds_done) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& c : cells)
        out.push_back({{"spot", sim::to_string(c.spot)},
                       {"tips", sim::to_string(c.tips)},
                       {"trials", c.trials},
                       {"successes", c.successes},
                       {"unstable", c.unstable},
                       {"slipped_closing", c.slipped_closing},
                       {"slipped_lifting", c.slipped_lifting},
                       {"ball_only", c.ball_only},
                       {"successes_through_ball", c.successes_through_ball},
                       {"no_spot", c.no_spot},
                       {"median_ridge_mm", c.median_ridge_mm},
                       {"h_min_m", opt.base.capture.h_min_m},
                       {"seeds", {o->first_seed, o->first_seed + seeds_done - 1}}});
      return out;
    };
    const auto cells = sim::run_calibration(
        opt,
        [&](int done, int total, const sim::PinchResult& r) {
          if (o->verbose) {
            const int n_cells = static_cast<int>(opt.spots.size() * opt.tips.size());
            const int c = (done - 1) % n_cells;
            std::cerr << "seed " << o->first_seed + (done - 1) / n_cells << " "
                      << sim::to_string(opt.spots[c / opt.tips.size()]) << "/"
                      << sim::to_string(opt.tips[c % opt.tips.size()])
                      << ": "
                      // run_calibration reports a bag without the spot with a default result
                      // (outcome unstable, no reason): it is counted as no_spot, not unstable.
                      << (r.outcome == sim::GraspOutcome::kUnstable && r.unstable_reason.empty()
                              ? std::string("no_spot")
                              : sim::to_string(r.outcome))
                      << " ridge " << std::fixed << std::setprecision(1) << 1000 * r.ridge_height_m
                      << " mm, fold " << 1000 * r.fold_height_m << " mm, caught " << r.n_caught
                      << ", slipped " << r.n_slipped << ", lifted " << std::setprecision(2)
                      << r.lifted_fraction << (r.ball_held ? ", ball held" : "")
                      << std::setprecision(1);
            if (r.decided_after_s < 0)
              std::cerr << ", undecided";
            else
              std::cerr << ", decided after " << r.decided_after_s << " s";
            std::cerr << ", sim " << r.sim_s << " s, wall " << r.wall_s << " s"
                      << ", zone heights mm [";
            for (double h : r.zone_heights_m) std::cerr << " " << std::setprecision(1) << 1000 * h;
            std::cerr << " ]";
            if (r.n_caught > 0)  // holding diagnostics (CaptureState::max_load_to_cap, ...)
              std::cerr << ", load/cap max " << std::setprecision(2) << r.max_load_to_cap
                        << ", sliding steps " << r.slide_steps << ", slid " << std::setprecision(1)
                        << 1000 * r.max_slide_m << " mm";
            std::cerr << ", peak speed " << std::setprecision(2) << r.peak_speed << " at dof "
                      << r.peak_speed_dof;
            std::cerr << (r.unstable_reason.empty() ? "" : " (" + r.unstable_reason + ")") << "\n";
            return;
          }
          std::cerr << "\rcalibrate: " << done << "/" << total << std::flush;
        },
        [&](int seeds_done, const std::vector<sim::CalibrationCell>& partial) {
          if (o->out.empty()) return;
          // Written after every seed (all cells), through a temporary file: a run stopped early
          // leaves the table of the seeds it finished.
          const std::string tmp = o->out + ".tmp";
          std::ofstream(tmp) << to_json(partial, seeds_done).dump(2) << "\n";
          std::rename(tmp.c_str(), o->out.c_str());
        });
    std::cerr << "\n";
    if (o->json) {
      std::cout << to_json(cells, o->seeds).dump(2) << "\n";
      return;
    }
    std::cout << "spot    tips    success  slipped(close/lift)  ball_only  unstable  ridge_mm\n";
    for (const auto& c : cells)
      std::cout << std::left << std::setw(8) << sim::to_string(c.spot) << std::setw(8)
                << sim::to_string(c.tips) << std::setw(9)
                << (std::to_string(c.successes) + "/" + std::to_string(c.trials)) << std::setw(21)
                << (std::to_string(c.slipped_closing) + "/" + std::to_string(c.slipped_lifting))
                << std::setw(11) << c.ball_only << std::setw(10) << c.unstable << std::fixed
                << std::setprecision(1) << c.median_ridge_mm << "\n";
  });
}

void add_pinch(CLI::App& sim) {
  auto* cmd =
      sim.add_subcommand("pinch", "One scripted pinch at a spot; prints the outcome as JSON");
  struct Opts {
    std::string spot = "crease", tips = "tape";
    std::uint64_t seed = 0;
    std::string config;  ///< --config: the system configuration file (its sim section)
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--spot", o->spot, "flat, crease, edge or ball");
  cmd->add_option("--tips", o->tips, "rubber or tape");
  cmd->add_option("--seed", o->seed, "Seed");
  add_config_option(cmd, o->config);
  cmd->callback([o] {
    sim::SimConfig cfg = load_world_config(o->config);
    const auto spot = sim::parse_pinch_spot(o->spot);
    cfg.tips = sim::parse_tip_material(o->tips);
    cfg.bag = spot == sim::PinchSpot::kCrease ? sim::BagState::kCrumpled : sim::BagState::kFlat;
    cfg.seed = o->seed;
    sim::World world(cfg);
    if (!world.prepare()) {
      std::cerr << "clearbag lab pinch: unstable while preparing: " << world.status().reason
                << "\n";
      exit_code() = kExitFailure;
      return;
    }
    std::mt19937_64 rng(cfg.seed * 7919 + static_cast<int>(spot));
    const auto g = sim::choose_spot(world, spot, rng);
    if (!g) {
      std::cerr << "clearbag lab pinch: this bag has no " << o->spot << " spot\n";
      exit_code() = kExitNoGrasp;
      return;
    }
    const auto r = sim::run_scripted_pinch(world, *g);
    nlohmann::json j = {
        {"seed", cfg.seed},
        {"spot", o->spot},
        {"tips", o->tips},
        {"label", sim::to_string(r.label)},
        {"outcome", sim::to_string(r.outcome)},
        {"caught_at_close", r.caught_at_close},
        {"decided_after_s", r.decided_after_s},
        {"ridge_mm", 1000 * r.ridge_height_m},
        {"n_caught", r.n_caught},
        {"n_slipped", r.n_slipped},
        {"lifted_fraction", r.lifted_fraction},
        {"ball_held", r.ball_held},
        {"sim_s", r.sim_s},
        {"wall_s", r.wall_s},
        {"peak_speed", r.peak_speed},
        {"peak_speed_dof", r.peak_speed_dof},
        {"grasp",
         {{"x", g->p_WG.x()}, {"y", g->p_WG.y()}, {"z", g->p_WG.z()}, {"theta", g->theta_rad}}}};
    if (!r.unstable_reason.empty()) j["reason"] = r.unstable_reason;
    std::cout << j.dump(2) << "\n";
  });
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto* sim = app.add_subcommand(
      "sim", "Simulated grasp trials, sweeps, rendered frames and sim-verified data sets");
  sim->require_subcommand(1);
  add_trials_subcommands(*sim);
  add_sim_render_command(*sim);
}

void add_lab_command(CLI::App& app) {
  auto* lab = app.add_subcommand(
      "lab",
      "Research and calibration of the simulation: scripted pinches, realism, where planners aim");
  lab->group("Research");
  lab->require_subcommand(1);
  add_calibrate(*lab);
  add_pinch(*lab);
  add_sim_realism_command(*lab);
  add_sim_choices_command(*lab);
  add_sim_aims_command(*lab);
  add_sim_judge_command(*lab);
  add_sim_fit_command(*lab);
}

}  // namespace clearbag::cli

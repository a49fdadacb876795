// clearbag lab choices: where the paper's classical planner lands on real and on simulated frames.
//
// For every frame the classical planner (unchanged, paper_setup.md) is run and its chosen contour
// is described: the centroid's distance from the ball centre in ball radii, the contour's
// perimeter, and whether the contour runs along the bag's outline. On 64x36 data frames (the real
// recordings, and simulated frames cropped and resized the same way) the outline is estimated
// from colour alone (the boundary between mat-coloured and other pixels), so real and simulated
// frames are judged by the same rule; on simulated full frames it is also judged by ground truth
// (the contour's points mapped to the table and their distance to the seal ring).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/sim_camera.hpp"
#include "clearbag/sim/texture_stats.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"
#include "sim/texture_report.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

namespace {

double fraction_in(const std::vector<cv::Point>& pts, const cv::Mat& band) {
  if (pts.empty()) return 0.0;
  int in = 0;
  for (const auto& p : pts) in += band.at<std::uint8_t>(p) != 0;
  return static_cast<double>(in) / pts.size();
}

struct Choice {
  bool found = false;
  std::string reason;
  double ball_radius_px = 0, distance_radii = 0, perimeter_ref_px = 0, outline_fraction = 0;
  int contours = 0, qualifying = 0;
  const std::vector<cv::Point>* contour = nullptr;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
};

Choice choose(vision::ClassicalPlannerBase& planner, const RgbdFrame& frame, const cv::Mat& band) {
  Choice c;
  const PlanResult r = planner.plan(frame);
  const auto& d = planner.last_detection();
  c.contours = static_cast<int>(d.contours.size());
  c.qualifying = static_cast<int>(d.ranking.size());
  if (!r.found()) {
    c.reason = r.no_grasp_reason;
    return c;
  }
  const auto& best = d.ranking.front();
  c.found = true;
  c.ball_radius_px = d.ball->radius_px;
  c.distance_radii = (best.stats.centroid_px - d.ball->centre_px).norm() / d.ball->radius_px;
  c.perimeter_ref_px = best.stats.perimeter_px / d.px_scale;
  c.contour = &d.contours[best.contour_index];
  c.centroid_px = best.stats.centroid_px;
  c.outline_fraction = band.empty() ? 0.0 : fraction_in(*c.contour, band);
  return c;
}

nlohmann::json choice_json(const Choice& c) {
  nlohmann::json j = {{"found", c.found}, {"contours", c.contours}, {"qualifying", c.qualifying}};
  if (!c.found) {
    j["reason"] = c.reason;
    return j;
  }
  j["distance_ball_radii"] = c.distance_radii;
  j["perimeter_ref_px"] = c.perimeter_ref_px;
  j["outline_fraction"] = c.outline_fraction;
  j["u"] = c.centroid_px.x();
  j["v"] = c.centroid_px.y();
  return j;
}

struct Summary {
  int frames = 0, found = 0, outline = 0;
  std::vector<double> dist, per, qual, ring_mm;
  std::map<std::string, int> labels;
  int gt_outline = 0;
  void add(const Choice& c) {
    ++frames;
    qual.push_back(c.qualifying);
    if (!c.found) return;
    ++found;
    outline += c.outline_fraction >= 0.5;
    dist.push_back(c.distance_radii);
    per.push_back(c.perimeter_ref_px);
  }
  nlohmann::json json() const {
    nlohmann::json j = {{"frames", frames},
                        {"found", found},
                        {"on_outline", outline},
                        {"on_outline_fraction", found ? static_cast<double>(outline) / found : 0.0},
                        {"median_distance_ball_radii", sim::median(dist)},
                        {"median_perimeter_ref_px", sim::median(per)},
                        {"median_qualifying_contours", sim::median(qual)}};
    if (!ring_mm.empty()) {
      j["gt_on_outline"] = gt_outline;
      j["gt_on_outline_fraction"] = found ? static_cast<double>(gt_outline) / found : 0.0;
      j["gt_median_contour_to_seal_mm"] = sim::median(ring_mm);
      j["gt_landed_on"] = labels;
      // A good choice, as the paper judged its trials ("e.g. the bag's edge"): a centroid on the
      // sealed edge or on a raised crease by ground truth.
      int good = 0;
      for (const char* l : {"edge", "crease"})
        if (auto it = labels.find(l); it != labels.end()) good += it->second;
      j["gt_good_choices"] = good;
      j["gt_good_choice_fraction"] = found ? static_cast<double>(good) / found : 0.0;
    }
    return j;
  }
};

}  // namespace

void add_sim_choices_command(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "choices",
      "Where the classical planner's chosen contour lies (ball distance, on the outline?) on real "
      "and simulated frames");
  struct Opts {
    std::string real = CLEARBAG_DEFAULT_REAL_DIR, bags = "flat,crumpled", cache = "out/sim_cache";
    int n = 10;
    std::uint64_t first_seed = 0;
    bool json = false, per_frame = false;
    WorldOptions world;  ///< --bag-size-cm, --bag-nodes
    std::string planner = "classical";
    LookOptions look;    ///< --look, --look-file
    std::string config;  ///< --config: the system configuration file
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--real", o->real, "Folder of real sessions ('' = none)");
  cmd->add_option("--n", o->n, "Simulated states per bag state (seeds first-seed ..)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--first-seed", o->first_seed, "First seed (default 0: the sweeps' seeds)");
  cmd->add_option("--bag", o->bags, "Comma-separated: flat, crumpled");
  cmd->add_option("--cache", o->cache, "Folder for settled bag states ('' = no cache)");
  cmd->add_option("--planner", o->planner, "classical, classical-exact or classical-depth");
  add_world_options(cmd, o->world, kBagGeometryOptions);
  add_config_option(cmd, o->config);
  add_look_options(cmd, o->look);
  cmd->add_flag("--per-frame", o->per_frame,
                "One JSON line per frame on stdout before the summary");
  cmd->add_flag("--json", o->json, "Print the summary as JSON");
  cmd->callback([o] {
    const trials::SimTrialConfig trial = load_system_config(o->config).sim_trial_config();
    const sim::SimCameraConfig camera = trial.camera_config();
    sim::SimConfig world_config = trial.world;
    apply_world_options(o->world, world_config);  // another bag size (--bag-size-cm, --bag-nodes)
    apply_look_options(o->look, world_config);
    auto planner = vision::make_classical_planner(o->planner);
    // The planner's view statistics (texture_report.hpp) of real sessions and sim data frames.
    auto view_planner = vision::make_classical_planner(o->planner);
    std::vector<TextureSet> real_view;
    TextureSet sim_view;
    std::vector<std::pair<std::string, TextureSet>> sim_view_parts;
    nlohmann::json out;
    const int band_half_64 = 1;  // 1 px at 64x36 = 10 px of the full frame, ~0.45 cm
    if (!o->real.empty()) {
      Summary s;
      for (const auto& session : read_sessions(o->real, {}, false)) {
        real_view.emplace_back();
        for (std::size_t i = 0; i < session.frames.size(); ++i) {
          real_view.back().add(session.frames[i].color_bgr, *view_planner);
          RgbdFrame f = session.frames[i];
          f.camera_model = std::make_shared<ScaleShiftCameraModel>(
              vision::paper_camera_for_image(f.width(), f.height(), vision::PaperFrameKind::kData));
          const cv::Mat band = boundary_band(not_mat_mask(f.color_bgr), band_half_64);
          const Choice c = choose(*planner, f, band);
          s.add(c);
          if (o->per_frame) {
            auto j = choice_json(c);
            j["set"] = "real_64x36";
            j["session"] = session.index;
            j["frame"] = i;
            std::cout << j.dump() << "\n";
          }
        }
      }
      out["real_64x36"] = s.json();
    }
    for (const std::string& bag : {std::string("flat"), std::string("crumpled")}) {
      if (o->bags.find(bag) == std::string::npos || o->n == 0) continue;
      Summary s64, sfull;
      sim_view_parts.emplace_back(bag, TextureSet{});
      int seg_agree = 0, seg_n = 0;
      for (int i = 0; i < o->n; ++i) {
        sim::SimConfig cfg = world_config;
        cfg.bag = sim::parse_bag_state(bag);
        cfg.seed = o->first_seed + i;
        sim::World world(cfg);
        if (!world.prepare(o->cache)) {
          std::cerr << "choices: seed " << cfg.seed << " " << bag
                    << " unstable: " << world.status().reason << "\n";
          continue;
        }
        // The first frame a pinch trial's planner sees: the arm where the World starts it, the
        // trial's settled camera (its renders and fresh sensor noise).
        sim::Renderer renderer(world);
        const RgbdFrame full =
            *sim::SimCamera(sim::SimCamera::Mode::kSettled, world, renderer, camera, cfg.seed)
                 .next_frame();
        const cv::Mat seg = renderer.render(cfg.seed * 1000003).seg;  // that render's segmentation
        // Ground truth on the full frame: the chosen contour's points on the table, to the seal.
        std::vector<Eigen::Vector2d> ring;
        for (int k : world.bag_layout().border_ring())
          ring.push_back(world.film_position_W(k).head<2>());
        const Choice cf = choose(*planner, full, cv::Mat());
        sfull.add(cf);
        double frac_gt = 0, med_mm = std::nan("");
        std::string landed;
        if (cf.found) {
          std::vector<double> dmm;
          int near = 0;
          const auto& pts = *cf.contour;
          const std::size_t step = std::max<std::size_t>(1, pts.size() / 400);
          for (std::size_t k = 0; k < pts.size(); k += step) {
            const auto p = full.camera_model->pixel_to_world({pts[k].x, pts[k].y});
            if (!p) continue;
            const double dd = sim::distance_to_closed_polyline(ring, p->head<2>());
            dmm.push_back(1000 * dd);
            near += dd < 0.015;
          }
          frac_gt = dmm.empty() ? 0.0 : static_cast<double>(near) / dmm.size();
          med_mm = sim::median(dmm);
          sfull.ring_mm.push_back(med_mm);
          sfull.gt_outline += frac_gt >= 0.5;
          const auto g = full.camera_model->pixel_to_world(cf.centroid_px);
          landed = g ? sim::to_string(world.classify_point(*g)) : "none";
          ++sfull.labels[landed];
        }
        // The data frame, judged like the real ones.
        RgbdFrame small;
        small.color_bgr = sim::to_data_frame(full.color_bgr);
        small.depth_m = sim::to_data_frame(full.depth_m);
        small.camera_model = std::make_shared<ScaleShiftCameraModel>(
            vision::paper_camera_for_image(64, 36, vision::PaperFrameKind::kData));
        const cv::Mat mask = not_mat_mask(small.color_bgr);
        const cv::Mat band = boundary_band(mask, band_half_64);
        const Choice cs = choose(*planner, small, band);
        s64.add(cs);
        sim_view.add(small.color_bgr, *view_planner);
        sim_view_parts.back().second.add(small.color_bgr, *view_planner);
        // How well the colour rule finds the film (ground truth: seg, film or ball in front).
        cv::Mat seg64, film64;
        cv::resize(seg(cv::Rect(seg.cols / 4, seg.rows / 4, seg.cols / 2, seg.rows / 2)), seg64,
                   {64, 36}, 0, 0, cv::INTER_NEAREST);
        film64 = (seg64 == sim::kSegFilm) | (seg64 == sim::kSegBall);
        cv::Mat agree = (film64 != 0) == (mask != 0);
        seg_agree += cv::countNonZero(agree);
        seg_n += static_cast<int>(agree.total());
        if (o->per_frame) {
          auto jf = choice_json(cf);
          jf["set"] = "sim_full_" + bag;
          jf["seed"] = cfg.seed;
          if (cf.found) {
            jf["gt_outline_fraction"] = frac_gt;
            jf["gt_median_contour_to_seal_mm"] = med_mm;
            jf["gt_landed_on"] = landed;
          }
          std::cout << jf.dump() << "\n";
          auto js = choice_json(cs);
          js["set"] = "sim_64x36_" + bag;
          js["seed"] = cfg.seed;
          js["film_share"] = cv::countNonZero(film64) / 2304.0;
          std::cout << js.dump() << "\n";
        }
        std::cerr << "\rchoices: " << bag << " " << i + 1 << "/" << o->n << std::flush;
      }
      std::cerr << "\n";
      out["sim_full_" + bag] = sfull.json();
      out["sim_64x36_" + bag] = s64.json();
      out["sim_64x36_" + bag]["colour_film_mask_agreement"] =
          seg_n ? static_cast<double>(seg_agree) / seg_n : 0.0;
    }
    if (sim_view.frames > 0 || !real_view.empty()) {
      out["planner_view_64x36"] = texture_report(real_view, sim_view, sim_view_parts);
      // Only the planner's statistics here (`lab realism` has the texture).
      for (auto it = out["planner_view_64x36"]["stats"].begin();
           it != out["planner_view_64x36"]["stats"].end();) {
        if (it.key().rfind("planner.", 0) != 0)
          it = out["planner_view_64x36"]["stats"].erase(it);
        else
          ++it;
      }
      out["planner_view_64x36"].erase("within_real_range");
      out["planner_view_64x36"].erase("compared");
    }
    if (o->json) {
      std::cout << out.dump(2) << "\n";
    } else {
      for (auto it = out.begin(); it != out.end(); ++it)
        std::cout << it.key() << ": " << it.value().dump() << "\n";
    }
  });
}

}  // namespace clearbag::cli

// clearbag lab aims: where a planner's best proposal lands on settled simulated bags, by ground
// truth, without physics (a fast stand-in for trials while developing a planner).
//
// For every seed the bag is settled (or loaded from the cache), the first frame a pinch trial
// would see is rendered (the arm where the World starts it, render seed seed * 1000003), the
// planner runs once, and its best proposal's point in W is classified (World::classify_point:
// crease, edge, flat, ball, off the bag) and measured against the seal ring: the distance in the
// table plane, on which side (inside or outside the ring polygon) and the height of the seal
// there. The planner sees only the frame (colour, depth, camera model); the ground truth is used
// only here, to judge.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/overlay.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

namespace {

// Winding number of a closed polygon around p (0: outside).
int winding(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  int w = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y());
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && cross > 0) ++w;
    } else if (b.y() <= p.y() && cross < 0) {
      --w;
    }
  }
  return w;
}

}  // namespace

void add_sim_aims_command(CLI::App& sim) {
  auto* cmd = sim.add_subcommand(
      "aims",
      "Where a planner's best proposal lands on settled bags by ground truth (no physics): one "
      "JSON line per seed and a summary");
  struct Opts {
    std::string planner = "border", planner_config, bags = "crumpled", cache = "out/sim_cache",
                images, config;
    int n = 10;
    std::uint64_t first_seed = 0;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--planner", o->planner, "Planner name (clearbag planners)");
  add_config_option(cmd, o->config);
  cmd->add_option("--planner-config", o->planner_config,
                  "The planner's JSON config (default: the --config file's planners section)");
  cmd->add_option("--bag", o->bags, "Comma-separated: flat, crumpled");
  cmd->add_option("--first-seed", o->first_seed, "First seed");
  cmd->add_option("--n", o->n, "Seeds per bag state")->check(CLI::Range(1, 100000));
  cmd->add_option("--cache", o->cache, "Folder for settled bag states ('' = no cache)");
  cmd->add_option(
      "--images", o->images,
      "Write DIR/<bag>_<seed>.png: the frame, the proposals and the seal ring by ground truth");
  cmd->callback([o] {
    planners::PlannerOptions po;
    po.name = o->planner;
    po.config_path = o->planner_config;
    const SystemConfig system = load_system_config(o->config);
    if (!o->config.empty()) po.settings = system.planner_settings();
    auto planner = planners::make_planner(po);
    if (!o->images.empty()) std::filesystem::create_directories(o->images);
    nlohmann::json summary;
    for (const std::string& bag : {std::string("flat"), std::string("crumpled")}) {
      if (o->bags.find(bag) == std::string::npos) continue;
      std::map<std::string, int> landed;
      int near_seal = 0, found = 0, seeds = 0;
      for (int i = 0; i < o->n; ++i) {
        sim::SimConfig cfg = system.sim_trial_config().world;
        cfg.bag = sim::parse_bag_state(bag);
        cfg.seed = o->first_seed + i;
        sim::World world(cfg);
        if (!world.prepare(o->cache)) {
          std::cerr << "aims: seed " << cfg.seed << " " << bag
                    << " unstable: " << world.status().reason << "\n";
          continue;
        }
        ++seeds;
        RgbdFrame frame;
        cv::Mat color;
        {
          sim::Renderer renderer(world);
          const auto r = renderer.render(cfg.seed * 1000003);
          frame.color_bgr = r.color_bgr;
          frame.depth_m = r.depth_sensor_m;
          color = r.color_bgr;
        }
        frame.intrinsics = sim::camera_intrinsics(cfg.camera);
        frame.camera_model = world.camera_model();
        const PlanResult result = planner->plan(frame);
        nlohmann::json j = {{"bag", bag}, {"seed", cfg.seed}, {"found", result.found()}};
        std::vector<Eigen::Vector2d> ring;
        std::vector<double> ring_z;
        for (int k : world.bag_layout().border_ring()) {
          const Eigen::Vector3d q = world.film_position_W(k);
          ring.push_back(q.head<2>());
          ring_z.push_back(q.z() - world.config().table_z_m);
        }
        std::string label = "none";
        if (!result.found()) {
          j["reason"] = result.no_grasp_reason;
        } else {
          ++found;
          nlohmann::json props = nlohmann::json::array();
          for (std::size_t k = 0; k < result.proposals.size(); ++k) {
            const GraspProposal& p = result.proposals[k];
            if (!p.pose) continue;
            const Eigen::Vector2d g = p.pose->p_WG.head<2>();
            double best = 1e9, z = 0;
            for (std::size_t s = 0; s < ring.size(); ++s) {
              const Eigen::Vector2d a = ring[s], b = ring[(s + 1) % ring.size()];
              const double len2 = (b - a).squaredNorm();
              const double t = len2 > 0 ? std::clamp((g - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
              const double dd = (a + t * (b - a) - g).norm();
              if (dd < best)
                best = dd, z = ring_z[s] + t * (ring_z[(s + 1) % ring.size()] - ring_z[s]);
            }
            const std::string l = sim::to_string(world.classify_point(p.pose->p_WG));
            nlohmann::json pj;
            pj["u"] = p.uv_px.x();
            pj["v"] = p.uv_px.y();
            pj["score"] = p.score.value_or(0.0);
            pj["landed_on"] = l;
            pj["seal_mm"] = 1000 * best;
            pj["inside"] = winding(ring, g) != 0;
            pj["seal_height_mm"] = 1000 * z;
            if (const auto* bp = dynamic_cast<const vision::BorderPlanner*>(planner.get())) {
              const auto& det = bp->last_detection();
              int bi = -1;
              double bd = 1e18;
              for (std::size_t s = 0; s < det.outline_px.size(); ++s) {
                const double dd = std::hypot(det.outline_px[s].x - p.uv_px.x(),
                                             det.outline_px[s].y - p.uv_px.y());
                if (dd < bd) bd = dd, bi = static_cast<int>(s);
              }
              if (bi >= 0 && std::isfinite(det.flange_clarity[bi]))
                pj["flange_clarity"] = det.flange_clarity[bi];
            }
            props.push_back(pj);
            if (k == 0) label = l, near_seal += best < 0.004;
          }
          j["proposals"] = props;
        }
        j["landed_on"] = label;
        ++landed[label];
        std::cout << j.dump() << "\n" << std::flush;
        if (!o->images.empty()) {
          cv::Mat img = color.clone();
          std::vector<cv::Point> poly;
          for (std::size_t s = 0; s < ring.size(); ++s) {
            const auto px = frame.camera_model->world_to_pixel(
                Eigen::Vector3d(ring[s].x(), ring[s].y(), world.config().table_z_m + ring_z[s]));
            if (px)
              poly.emplace_back(static_cast<int>(std::lround(px->x())),
                                static_cast<int>(std::lround(px->y())));
          }
          cv::polylines(img, poly, true, {255, 0, 0}, 1, cv::LINE_AA);
          img = vision::draw_proposals_overlay(img, result, 60);
          cv::putText(img, bag + " seed " + std::to_string(cfg.seed) + ": " + label, {10, 24},
                      cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 2, cv::LINE_AA);
          cv::imwrite(o->images + "/" + bag + "_" + std::to_string(cfg.seed) + ".png", img);
        }
        std::cerr << "\raims: " << bag << " " << i + 1 << "/" << o->n << std::flush;
      }
      std::cerr << "\n";
      summary[bag] = {{"seeds", seeds},
                      {"found", found},
                      {"landed_on", landed},
                      {"best_within_4mm_of_seal", near_seal}};
    }
    std::cout << nlohmann::json({{"summary", summary}}).dump() << "\n";
  });
}

}  // namespace clearbag::cli

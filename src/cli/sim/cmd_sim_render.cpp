// clearbag sim render (one RGB-D frame of a settled bag state, with ground truth) and clearbag lab
// realism (rendered states against the real frames).
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/io/rgbd_frame.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"

namespace clearbag::cli {

void add_sim_render_command(CLI::App& sim) {
  auto* cmd = sim.add_subcommand("render", "Render one frame of a bag state: color.png, depth.png (mm), seg.png, overlay.png, camera.json");
  struct Opts {
    std::string bag = "crumpled", out = "out/sim_render", cache = "out/sim_cache";
    std::uint64_t seed = 0;
    WorldOptions world;  ///< --bag-size-cm, --bag-nodes
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--bag", o->bag, "flat or crumpled");
  cmd->add_option("--seed", o->seed, "Seed of the bag state");
  cmd->add_option("--out", o->out, "Output folder");
  cmd->add_option("--cache", o->cache, "Folder for settled bag states (default out/sim_cache; '' = settle afresh)");
  add_world_options(cmd, o->world, kBagGeometryOptions);
  cmd->callback([o] {
    sim::SimConfig cfg;
    cfg.bag = sim::parse_bag_state(o->bag);
    cfg.seed = o->seed;
    apply_world_options(o->world, cfg);
    sim::World world(cfg);
    if (!world.prepare(o->cache)) {
      std::cerr << "clearbag sim render: unstable: " << world.status().reason << "\n";
      exit_code() = kExitFailure;
      return;
    }
    sim::Renderer renderer(world);
    const auto t0 = std::chrono::steady_clock::now();
    const auto f = renderer.render(o->seed);
    const double ms = 1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::filesystem::create_directories(o->out);
    cv::imwrite(o->out + "/color.png", f.color_bgr);
    cv::imwrite(o->out + "/depth.png", depth_m_to_mm(f.depth_sensor_m));
    cv::imwrite(o->out + "/seg.png", f.seg * 60);
    // Overlay: ball, film outline, raised creases and the seal, by ground truth.
    cv::Mat overlay = f.color_bgr.clone();
    const auto cam = world.camera_model();
    for (int v = 0; v < overlay.rows; v += 4) {
      for (int u = 0; u < overlay.cols; u += 4) {
        if (f.seg.at<std::uint8_t>(v, u) != sim::kSegFilm && f.seg.at<std::uint8_t>(v, u) != sim::kSegBall) continue;
        const auto p = cam->pixel_to_world({u, v});
        if (!p) continue;
        const auto label = world.classify_point(*p);
        cv::Scalar c = label == sim::SpotLabel::kCrease ? cv::Scalar(0, 0, 255)
                       : label == sim::SpotLabel::kEdge ? cv::Scalar(255, 0, 0)
                       : label == sim::SpotLabel::kBall ? cv::Scalar(0, 255, 255)
                                                        : cv::Scalar(0, 255, 0);
        cv::circle(overlay, {u, v}, 1, c, -1);
      }
    }
    cv::imwrite(o->out + "/overlay.png", overlay);
    const auto K = sim::camera_intrinsics(cfg.camera);
    const Eigen::Isometry3d X_WC = sim::camera_pose_X_WC(cfg.camera);
    nlohmann::json j = {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy},
                        {"cx", K.cx}, {"cy", K.cy}, {"grasp_z_m", -0.015}, {"render_ms", ms},
                        {"seed", o->seed}, {"bag", o->bag}};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) j["X_WC"][r][c] = X_WC.matrix()(r, c);
    std::ofstream(o->out + "/camera.json") << j.dump(2) << "\n";
    std::cout << "wrote " << o->out << " (render " << ms << " ms)\n";
  });

}

void add_sim_realism_command(CLI::App& lab) {
  auto* rc = lab.add_subcommand("realism", "Compare rendered states with the real frames (paper npy format)");
  struct ROpts {
    std::string real = CLEARBAG_DEFAULT_REAL_DIR, montage_path, sim_montage_path, look, cache = "out/sim_cache";
    int n = 8;
    bool json = false, regions = false;
    WorldOptions world;  ///< --bag-size-cm, --bag-nodes
  };
  auto r = std::make_shared<ROpts>();
  rc->add_option("--real", r->real, "Folder of real sessions (rgb_frames_K.npy, depth_frames_K.npy)");
  rc->add_option("--n", r->n, "Random states to render (half flat, half crumpled)")->check(CLI::Range(1, 1000));
  rc->add_option("--montage", r->montage_path, "Write a sim (top) vs real (bottom) montage PNG");
  rc->add_option("--sim-montage", r->sim_montage_path,
                 "Write the simulated frames alone (no real frame: safe to commit)");
  rc->add_flag("--json", r->json, "Print JSON");
  rc->add_option("--look", r->look,
                 "Change the film look for this run: name=value[,name=value] (FilmLook fields; colours b/g/r)");
  rc->add_flag("--regions", r->regions,
               "Also statistics per colour region (mat, film, ball, zip by one colour rule) for sim and real");
  rc->add_option("--cache", r->cache, "Folder for settled bag states (default out/sim_cache; '' = settle afresh)");
  add_world_options(rc, r->world, kBagGeometryOptions);
  rc->callback([r] {
    const sim::FilmLook look = sim::with_look_overrides(sim::FilmLook{}, r->look);
    const auto sessions = read_sessions(r->real, {}, false);
    std::vector<cv::Mat> sim_c, sim_d, all_c, all_d;
    for (int i = 0; i < r->n; ++i) {
      sim::SimConfig cfg;
      cfg.bag = i % 2 ? sim::BagState::kCrumpled : sim::BagState::kFlat;
      cfg.seed = 1000 + i;
      apply_world_options(r->world, cfg);  // another bag size (--bag-size-cm, --bag-nodes)
      sim::World world(cfg);
      if (!world.prepare(r->cache)) continue;
      // The recordings show the bag alone: the arm is turned away (j0 + 1.5 rad) so that neither
      // it nor its shadow is in the crop.
      JointVector q_park = world.robot().q_neutral;
      q_park[0] += 1.5;
      world.set_arm_configuration(q_park);
      sim::Renderer renderer(world, look);
      const auto f = renderer.render(cfg.seed);
      sim_c.push_back(sim::to_data_frame(f.color_bgr));
      sim_d.push_back(sim::to_data_frame(depth_m_to_mm(f.depth_sensor_m)));
      std::cerr << "\rrealism: rendered " << i + 1 << "/" << r->n << std::flush;
    }
    std::cerr << "\n";
    const auto s_sim = sim::frame_set_stats(sim_c, sim_d);
    nlohmann::json j;
    double best = 1e9;
    for (const auto& s : sessions) {
      std::vector<cv::Mat> c, d;
      for (const auto& f : s.frames) {
        c.push_back(f.color_bgr);
        if (f.has_depth()) d.push_back(depth_m_to_mm(f.depth_m));
        all_c.push_back(f.color_bgr);
        if (f.has_depth()) all_d.push_back(depth_m_to_mm(f.depth_m));
      }
      const double dist = sim::hsv_bhattacharyya(s_sim, sim::frame_set_stats(c, d));
      j["hsv_bhattacharyya_per_session"][std::to_string(s.index)] = dist;
      best = std::min(best, dist);
    }
    const auto s_real = sim::frame_set_stats(all_c, all_d);
    j["hsv_bhattacharyya"] = best;
    j["hsv_bhattacharyya_all_real"] = sim::hsv_bhattacharyya(s_sim, s_real);
    j["white_fraction_sim"] = s_sim.white_fraction;
    j["white_fraction_real"] = s_real.white_fraction;
    j["edge_density_sim"] = s_sim.edge_density;
    j["edge_density_real"] = s_real.edge_density;
    j["depth_zero_sim"] = s_sim.depth_zero;
    j["depth_zero_real"] = s_real.depth_zero;
    j["frames_sim"] = s_sim.frames;
    if (!r->look.empty()) j["look"] = r->look;
    if (r->regions) {
      const auto rs = sim::region_stats(sim_c), rr = sim::region_stats(all_c);
      for (std::size_t k = 0; k < rs.size(); ++k) {
        const std::string name = sim::colour_region_name(static_cast<sim::ColourRegion>(k));
        // The H x S histogram summed over one axis, in percent (1 decimal).
        auto marginal = [](const cv::Mat& h, int dim) {
          cv::Mat m;
          cv::reduce(h, m, dim, cv::REDUCE_SUM, CV_32F);
          std::vector<double> v;
          for (int k = 0; k < static_cast<int>(m.total()); ++k)
            v.push_back(std::round(1000.0 * m.at<float>(k)) / 10.0);
          return v;
        };
        auto put = [&](const sim::RegionStats& x) {
          return nlohmann::json{{"share", x.share},
                                {"mean_bgr", {x.mean_bgr[0], x.mean_bgr[1], x.mean_bgr[2]}},
                                {"min_channel_p10_p50_p90", {x.min_p10, x.min_p50, x.min_p90}},
                                {"white_fraction", x.white_fraction},
                                {"edge_density", x.edge_density},
                                {"edge_share", x.edge_share},
                                {"hue_hist", marginal(x.hsv_hist, 1)},
                                {"sat_hist", marginal(x.hsv_hist, 0)}};
        };
        j["regions"][name]["sim"] = put(rs[k]);
        j["regions"][name]["real"] = put(rr[k]);
        if (cv::sum(rs[k].hsv_hist)[0] > 0 && cv::sum(rr[k].hsv_hist)[0] > 0)
          j["regions"][name]["hsv_bhattacharyya"] =
              cv::compareHist(rs[k].hsv_hist, rr[k].hsv_hist, cv::HISTCMP_BHATTACHARYYA);
      }
    }
    j["frames_real"] = s_real.frames;
    if (!r->montage_path.empty()) {
      std::vector<cv::Mat> real_pick;
      for (std::size_t k = 0; k < all_c.size() && real_pick.size() < sim_c.size(); k += std::max<std::size_t>(1, all_c.size() / sim_c.size()))
        real_pick.push_back(all_c[k]);
      cv::imwrite(r->montage_path, sim::montage(sim_c, real_pick, static_cast<int>(sim_c.size()), 4));
      j["montage"] = r->montage_path;
    }
    if (!r->sim_montage_path.empty()) {
      const cv::Mat both = sim::montage(sim_c, {}, static_cast<int>(sim_c.size()), 4);
      cv::imwrite(r->sim_montage_path, both(cv::Rect(0, 0, both.cols, 36 * 4)));
      j["sim_montage"] = r->sim_montage_path;
    }
    if (r->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      for (auto it = j.begin(); it != j.end(); ++it)
        if (!it.value().is_object()) std::cout << it.key() << ": " << it.value() << "\n";
    }
  });
}

}  // namespace clearbag::cli

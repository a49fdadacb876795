// clearbag sim render: one RGB-D frame of a settled bag state, with ground truth.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/io/rgbd_frame.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

void add_sim_render_command(CLI::App& sim) {
  auto* cmd = sim.add_subcommand("render",
                                 "Render one frame of a bag state: color.png, depth.png (mm), "
                                 "seg.png, overlay.png, camera.json");
  struct Opts {
    std::string bag = "crumpled", out = "out/sim_render", cache = "out/sim_cache";
    std::uint64_t seed = 0;
    WorldOptions world;  ///< --bag-size-cm, --bag-nodes
    LookOptions look;    ///< --look, --look-file
    std::string config;  ///< --config: the system configuration file
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--bag", o->bag, "flat or crumpled");
  cmd->add_option("--seed", o->seed, "Seed of the bag state");
  cmd->add_option("--out", o->out, "Output folder");
  cmd->add_option("--cache", o->cache,
                  "Folder for settled bag states (default out/sim_cache; '' = settle afresh)");
  add_world_options(cmd, o->world, kBagGeometryOptions);
  add_config_option(cmd, o->config);
  add_look_options(cmd, o->look);
  cmd->callback([o] {
    sim::SimConfig cfg = load_world_config(o->config);
    cfg.bag = sim::parse_bag_state(o->bag);
    cfg.seed = o->seed;
    apply_world_options(o->world, cfg);
    apply_look_options(o->look, cfg);
    sim::World world(cfg);
    if (!world.prepare(o->cache)) {
      std::cerr << "clearbag sim render: unstable: " << world.status().reason << "\n";
      exit_code() = kExitFailure;
      return;
    }
    sim::Renderer renderer(world);
    const auto t0 = std::chrono::steady_clock::now();
    const auto f = renderer.render(o->seed);
    const double ms =
        1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::filesystem::create_directories(o->out);
    cv::imwrite(o->out + "/color.png", f.color_bgr);
    cv::imwrite(o->out + "/depth.png", depth_m_to_mm(f.depth_sensor_m));
    cv::imwrite(o->out + "/seg.png", f.seg * 60);
    // Overlay: ball, film outline, raised creases and the seal, by ground truth.
    cv::Mat overlay = f.color_bgr.clone();
    const auto cam = world.camera_model();
    for (int v = 0; v < overlay.rows; v += 4) {
      for (int u = 0; u < overlay.cols; u += 4) {
        if (f.seg.at<std::uint8_t>(v, u) != sim::kSegFilm &&
            f.seg.at<std::uint8_t>(v, u) != sim::kSegBall)
          continue;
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
    nlohmann::json j = {{"width", K.width},    {"height", K.height}, {"fx", K.fx},
                        {"fy", K.fy},          {"cx", K.cx},         {"cy", K.cy},
                        {"grasp_z_m", -0.015}, {"render_ms", ms},    {"seed", o->seed},
                        {"bag", o->bag}};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) j["X_WC"][r][c] = X_WC.matrix()(r, c);
    std::ofstream(o->out + "/camera.json") << j.dump(2) << "\n";
    std::cout << "wrote " << o->out << " (render " << ms << " ms)\n";
  });
}

}  // namespace clearbag::cli

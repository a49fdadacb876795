// clearbag lab realism: simulated frames against the real recordings, through the paper's data
// pipeline (centre quarter, one linear resize): colour histograms, whites, edges and depth zeros,
// per colour region, and texture statistics at 64x36 and 256x144 with the real sessions' range.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/io/rgbd_frame.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/sim_camera.hpp"
#include "commands.hpp"
#include "sim/sim_cli.hpp"
#include "sim/texture_report.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

namespace {

struct ROpts {
  std::string real = CLEARBAG_DEFAULT_REAL_DIR, montage_path, sim_montage_path, sim_frames,
              cache = "out/sim_cache", config;  ///< config: --config, the system configuration file
  int n = 8;
  std::uint64_t first_seed = 1000;
  bool json = false, regions = false;
  WorldOptions world;  ///< --bag-size-cm, --bag-nodes
  LookOptions look;    ///< --look, --look-file
};

// The data-frame sizes the texture is compared at: the data set's, and the authors' intermediate.
const cv::Size kSizes[] = {{64, 36}, {256, 144}};
std::string size_name(const cv::Size& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// The frames of the rendered states: each state's first kFramesPerState camera frames, in order
// (frames k * kFramesPerState + j), so consecutive frames of one state measure the camera noise.
struct SimFrames {
  static constexpr int kFramesPerState = 2;
  std::vector<cv::Mat> c64, d64;              ///< 64x36 colour and depth [mm], every frame
  std::vector<std::vector<cv::Mat>> by_size;  ///< per kSizes, colour, every frame
  std::vector<bool> crumpled;                 ///< per frame
  std::vector<cv::Mat> first64;               ///< each state's first frame at 64x36 (montages)
};

// Renders n states (seeds first_seed.., flat and crumpled alternately) as the recordings show the
// bag: the arm turned away (j0 + 1.5 rad) so that neither it nor its shadow is in the crop. A
// state's frames are the first ones a pinch trial's planner would see of it: the trial's settled
// camera (`camera`: its renders, each with its own draw of the lights and exposure, and fresh
// sensor noise on every frame).
SimFrames render_states(const ROpts& r, const sim::SimConfig& world_config,
                        const sim::SimCameraConfig& camera) {
  SimFrames out;
  out.by_size.resize(std::size(kSizes));
  for (int i = 0; i < r.n; ++i) {
    sim::SimConfig cfg = world_config;
    cfg.bag = i % 2 ? sim::BagState::kCrumpled : sim::BagState::kFlat;
    cfg.seed = r.first_seed + i;
    sim::World world(cfg);
    if (!world.prepare(r.cache)) continue;
    JointVector q_park = world.robot().q_neutral;
    q_park[0] += 1.5;
    world.set_arm_configuration(q_park);
    sim::Renderer renderer(world);
    sim::SimCamera trial_camera(sim::SimCamera::Mode::kSettled, world, renderer, camera, cfg.seed);
    for (int j = 0; j < SimFrames::kFramesPerState; ++j) {
      const RgbdFrame f = *trial_camera.next_frame();
      out.c64.push_back(sim::to_data_frame(f.color_bgr));
      out.d64.push_back(sim::to_data_frame(depth_m_to_mm(f.depth_m)));
      out.crumpled.push_back(cfg.bag == sim::BagState::kCrumpled);
      if (j == 0) out.first64.push_back(out.c64.back());
      for (std::size_t k = 0; k < std::size(kSizes); ++k) {
        out.by_size[k].push_back(sim::to_pipeline_frame(f.color_bgr, kSizes[k]));
        if (!r.sim_frames.empty()) {
          std::filesystem::create_directories(r.sim_frames);
          cv::imwrite(r.sim_frames + "/" + sim::to_string(cfg.bag) + "_" +
                          std::to_string(cfg.seed) + "_" + std::to_string(j) + "_" +
                          size_name(kSizes[k]) + ".png",
                      out.by_size[k].back());
        }
      }
    }
    std::cerr << "\rrealism: rendered " << i + 1 << "/" << r.n << std::flush;
  }
  std::cerr << "\n";
  if (!r.sim_frames.empty() && !out.c64.empty()) {
    // The 64x36 frames also as session 0 in the recordings' format, for what reads those.
    Session s;
    for (std::size_t k = 0; k < out.c64.size(); ++k) {
      RgbdFrame f;
      f.color_bgr = out.c64[k];
      out.d64[k].convertTo(f.depth_m, CV_32F, 1e-3);
      s.frames.push_back(std::move(f));
    }
    write_session(r.sim_frames, s);
  }
  return out;
}

// Region statistics (sim/realism.hpp region_stats) of sim and real, side by side.
nlohmann::json region_report(const std::vector<cv::Mat>& sim_c,
                             const std::vector<cv::Mat>& real_c) {
  nlohmann::json j;
  const auto rs = sim::region_stats(sim_c), rr = sim::region_stats(real_c);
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
  for (std::size_t k = 0; k < rs.size(); ++k) {
    const std::string name = sim::colour_region_name(static_cast<sim::ColourRegion>(k));
    j[name]["sim"] = put(rs[k]);
    j[name]["real"] = put(rr[k]);
    if (cv::sum(rs[k].hsv_hist)[0] > 0 && cv::sum(rr[k].hsv_hist)[0] > 0)
      j[name]["hsv_bhattacharyya"] =
          cv::compareHist(rs[k].hsv_hist, rr[k].hsv_hist, cv::HISTCMP_BHATTACHARYYA);
  }
  return j;
}

// Texture per size: the real sessions whose frames have that size, against the sim frames.
nlohmann::json texture_reports(const SimFrames& s, const std::vector<Session>& sessions,
                               std::string& table) {
  nlohmann::json j;
  auto planner = vision::make_classical_planner("classical");
  for (std::size_t k = 0; k < std::size(kSizes); ++k) {
    TextureSet all;
    std::vector<std::pair<std::string, TextureSet>> parts = {{"flat", {}}, {"crumpled", {}}};
    const auto& frames = s.by_size[k];
    for (std::size_t i = 0; i < frames.size(); ++i) {
      auto& part = parts[s.crumpled[i] ? 1 : 0].second;
      all.add(frames[i], *planner);
      part.add(frames[i], *planner);
      if (i % SimFrames::kFramesPerState == 0) continue;
      all.add_pair(frames[i - 1], frames[i]);  // consecutive frames of one state
      part.add_pair(frames[i - 1], frames[i]);
    }
    std::vector<TextureSet> real;
    for (const auto& session : sessions) {
      TextureSet t;
      const cv::Mat* previous = nullptr;  // consecutive recorded frames: the camera noise
      for (const auto& f : session.frames) {
        if (f.color_bgr.size() != kSizes[k]) continue;
        t.add(f.color_bgr, *planner);
        if (previous) t.add_pair(*previous, f.color_bgr);
        previous = &f.color_bgr;
      }
      if (t.frames > 0) real.push_back(t);
    }
    j[size_name(kSizes[k])] = texture_report(real, all, parts);
    table += texture_table(j[size_name(kSizes[k])], size_name(kSizes[k]));
  }
  return j;
}

void run_realism(const ROpts& r) {
  const trials::SimTrialConfig trial = load_system_config(r.config).sim_trial_config();
  sim::SimConfig world_config = trial.world;
  apply_world_options(r.world, world_config);  // another bag size (--bag-size-cm, --bag-nodes)
  apply_look_options(r.look, world_config);
  const auto sessions = read_sessions(r.real, {}, false);
  const SimFrames s = render_states(r, world_config, trial.camera_config());
  std::vector<cv::Mat> all_c, all_d;
  nlohmann::json j;
  std::string table;
  if (!s.c64.empty()) {
    const auto s_sim = sim::frame_set_stats(s.c64, s.d64);
    double best = 1e9;
    for (const auto& session : sessions) {
      std::vector<cv::Mat> c, d;
      for (const auto& f : session.frames) {
        c.push_back(f.color_bgr);
        if (f.has_depth()) d.push_back(depth_m_to_mm(f.depth_m));
      }
      all_c.insert(all_c.end(), c.begin(), c.end());
      all_d.insert(all_d.end(), d.begin(), d.end());
      const double dist = sim::hsv_bhattacharyya(s_sim, sim::frame_set_stats(c, d));
      j["hsv_bhattacharyya_per_session"][std::to_string(session.index)] = dist;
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
    j["frames_real"] = s_real.frames;
    if (r.regions) j["regions"] = region_report(s.c64, all_c);
  }
  j["texture"] = texture_reports(s, sessions, table);
  if (!r.config.empty()) j["config"] = r.config;
  if (!r.look.look.empty()) j["look"] = r.look.look;
  if (!r.look.look_file.empty()) j["look_file"] = r.look.look_file;
  const std::vector<cv::Mat>& first = s.first64;
  if (!r.montage_path.empty() && !first.empty()) {
    std::vector<cv::Mat> real_pick;
    for (std::size_t k = 0; k < all_c.size() && real_pick.size() < first.size();
         k += std::max<std::size_t>(1, all_c.size() / first.size()))
      real_pick.push_back(all_c[k]);
    cv::imwrite(r.montage_path, sim::montage(first, real_pick, static_cast<int>(first.size()), 4));
    j["montage"] = r.montage_path;
  }
  if (!r.sim_montage_path.empty() && !first.empty()) {
    const cv::Mat both = sim::montage(first, {}, static_cast<int>(first.size()), 4);
    cv::imwrite(r.sim_montage_path, both(cv::Rect(0, 0, both.cols, 36 * 4)));
    j["sim_montage"] = r.sim_montage_path;
  }
  if (r.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!it.value().is_object()) std::cout << it.key() << ": " << it.value() << "\n";
  std::cout << table;
}

}  // namespace

void add_sim_realism_command(CLI::App& lab) {
  auto* rc = lab.add_subcommand("realism",
                                "Compare rendered states with the real frames (paper npy format)");
  auto r = std::make_shared<ROpts>();
  rc->add_option("--real", r->real,
                 "Folder of real sessions (rgb_frames_K.npy, depth_frames_K.npy)");
  rc->add_option("--n", r->n,
                 "Random states to render (half flat, half crumpled; 0 = the real side alone)")
      ->check(CLI::Range(0, 1000));
  rc->add_option("--first-seed", r->first_seed, "Seed of the first state (default 1000)");
  rc->add_option("--montage", r->montage_path, "Write a sim (top) vs real (bottom) montage PNG");
  rc->add_option("--sim-montage", r->sim_montage_path,
                 "Write the simulated frames alone (no real frame: safe to commit)");
  rc->add_option("--sim-frames", r->sim_frames,
                 "Write each simulated data frame into this folder as BAG_SEED_FRAME_SIZE.png "
                 "(frames 0 and 1 of each state, 64x36 and 256x144), and the 64x36 ones as "
                 "session 0 in the recordings' npy format");
  rc->add_flag("--json", r->json, "Print JSON");
  add_config_option(rc, r->config);
  add_look_options(rc, r->look);
  rc->add_flag("--regions", r->regions,
               "Also colour statistics per region (mat, film, ball, zip by one colour rule) for "
               "sim and real");
  rc->add_option("--cache", r->cache,
                 "Folder for settled bag states (default out/sim_cache; '' = settle afresh)");
  add_world_options(rc, r->world, kBagGeometryOptions);
  rc->callback([r] { run_realism(*r); });
}

}  // namespace clearbag::cli

// Sim-verified training data in the paper's npy format.
#include "clearbag/trials/sim_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/pinch.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

void DatasetConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("dataset: " + what); };
  if (n < 1) bad("--n must be >= 1, got " + std::to_string(n));
  if (bags != "flat" && bags != "crumpled" && bags != "mixed")
    bad("bags must be flat, crumpled or mixed, got '" + bags + "'");
  if (tips != "rubber" && tips != "tape") bad("tips must be rubber or tape, got '" + tips + "'");
  if (max_candidates < 0 || max_candidates > 20)
    bad("max_candidates must be 0..20, got " + std::to_string(max_candidates));
  if (out_dir.empty()) bad("out_dir is empty");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    bad("shard must be i/n with 0 <= i < n, got " + std::to_string(shard_index) + "/" +
        std::to_string(shard_count));
  if (world.camera.width_px != 1280 || world.camera.height_px != 720)
    bad("the paper's data frames need a 1280x720 camera, got " +
        std::to_string(world.camera.width_px) + "x" + std::to_string(world.camera.height_px));
  world.validate();
}

Eigen::Vector2d full_to_data_px(const Eigen::Vector2d& uv) {
  return (uv - Eigen::Vector2d(320.0, 180.0)) / 10.0;
}
Eigen::Vector2d data_to_full_px(const Eigen::Vector2d& uv) {
  return uv * 10.0 + Eigen::Vector2d(320.0, 180.0);
}

bool dataset_sample_done(const std::string& labels_path) {
  if (!fs::exists(labels_path)) return false;
  // Written atomically, so a labels file is whole; one that does not parse (damaged, or written
  // by hand) is not taken for a finished sample: the sample is made again.
  try {
    const auto j = nlohmann::json::parse(read_whole_file(labels_path));
    return j.is_object() && j.contains("status");
  } catch (const std::exception&) {
    return false;
  }
}

namespace {

struct Candidate {
  std::string source;  // "planner:k" or "crease"
  GraspPose grasp;
  sim::PinchResult result;
};

RgbdFrame data_frame(const cv::Mat& color, const cv::Mat& depth_m) {
  RgbdFrame f;
  cv::resize(color(cv::Rect(320, 180, 640, 360)), f.color_bgr, {64, 36}, 0, 0, cv::INTER_AREA);
  // Depth: nearest (no averaging across missing readings).
  cv::resize(depth_m(cv::Rect(320, 180, 640, 360)), f.depth_m, {64, 36}, 0, 0, cv::INTER_NEAREST);
  return f;
}

}  // namespace

std::vector<DatasetSampleResult> make_sim_dataset(
    const DatasetConfig& c, const PlannerFactory& planners,
    const std::function<void(int, int, const DatasetSampleResult&)>& progress) {
  c.validate();
  fs::create_directories(c.out_dir);
  std::vector<DatasetSampleResult> out;
  auto planner = planners(c.planner);
  for (int k = 0; k < c.n; ++k) {
    if (k % c.shard_count != c.shard_index) continue;
    DatasetSampleResult res;
    res.seed = c.first_seed + static_cast<std::uint64_t>(k);
    const fs::path labels_path = fs::path(c.out_dir) / ("labels_" + std::to_string(k) + ".json");
    if (dataset_sample_done(labels_path.string())) {
      res.skipped = true;
      out.push_back(res);
      if (progress) progress(k + 1, c.n, res);
      continue;
    }
    sim::SimConfig wc = c.world;
    const std::string bag = c.bags == "mixed" ? (res.seed % 2 == 0 ? "flat" : "crumpled") : c.bags;
    wc.bag = sim::parse_bag_state(bag);
    wc.tips = sim::parse_tip_material(c.tips);
    wc.seed = res.seed;
    sim::World world(wc);
    nlohmann::json j = {
        {"seed", res.seed},
        {"bag", bag},
        {"tips", c.tips},
        {"planner", c.planner},
        {"verified_by", "scripted pinch (sim/pinch.hpp) from the saved settled state"}};
    if (!world.prepare(c.cache_dir)) {
      j["status"] = "unstable while settling: " + world.status().reason;
      write_file_atomically(labels_path.string(), j.dump(2) + "\n");
      out.push_back(res);
      if (progress) progress(k + 1, c.n, res);
      continue;
    }
    const sim::SimState s0 = world.save_state();
    world.restore_state(s0);
    sim::RenderedFrame rendered;
    {
      sim::Renderer renderer(world);
      rendered = renderer.render(res.seed * 1000003);
    }
    RgbdFrame frame;
    frame.color_bgr = rendered.color_bgr;
    frame.depth_m = rendered.depth_sensor_m;
    frame.intrinsics = sim::camera_intrinsics(wc.camera);
    frame.camera_model = world.camera_model();
    const CameraModel& cam = *frame.camera_model;

    std::vector<Candidate> cands;
    const PlanResult plan = planner->plan(frame);
    for (int i = 0; i < static_cast<int>(plan.proposals.size()) && i < c.max_candidates; ++i)
      if (plan.proposals[i].pose)
        cands.push_back({"planner:" + std::to_string(i), *plan.proposals[i].pose, {}});
    if (const auto crease = world.highest_crease()) {
      GraspPose g;
      g.p_WG = crease->first;
      g.p_WG.z() = cam.grasp_z_m();
      g.theta_rad = wrap_half_turn(std::atan2(crease->second.y(), crease->second.x()));
      cands.push_back({"crease", g, {}});
    }
    for (auto& cand : cands) {
      world.restore_state(s0);
      cand.result = sim::run_scripted_pinch(world, cand.grasp);
    }
    res.candidates = static_cast<int>(cands.size());
    std::vector<const Candidate*> wins;
    for (const auto& cand : cands)
      if (cand.result.outcome == sim::GraspOutcome::kSuccess) wins.push_back(&cand);
    std::stable_sort(wins.begin(), wins.end(), [](const Candidate* a, const Candidate* b) {
      return a->result.lifted_fraction > b->result.lifted_fraction;
    });
    res.successes = static_cast<int>(wins.size());

    auto label_of = [&](const GraspPose& g) -> std::optional<GraspLabel> {
      const auto uv = cam.world_to_pixel(g.p_WG);
      if (!uv) return std::nullopt;
      const double theta_img = cam.yaw_to_image_angle(g.p_WG, g.theta_rad);
      const Eigen::Vector2d d = full_to_data_px(*uv);
      return GraspLabel{d.x(), d.y(), theta_img * 180.0 / M_PI};
    };
    nlohmann::json tried = nlohmann::json::array(), ranked = nlohmann::json::array();
    for (const auto& cand : cands)
      tried.push_back({{"source", cand.source},
                       {"p_WG", {cand.grasp.p_WG.x(), cand.grasp.p_WG.y(), cand.grasp.p_WG.z()}},
                       {"theta_rad", cand.grasp.theta_rad},
                       {"landed_on", sim::to_string(cand.result.label)},
                       {"outcome", sim::to_string(cand.result.outcome)},
                       {"ball_held", cand.result.ball_held},
                       {"lifted_fraction", cand.result.lifted_fraction}});
    for (const Candidate* w : wins)
      if (const auto l = label_of(w->grasp))
        ranked.push_back({{"u_px", l->u_px},
                          {"v_px", l->v_px},
                          {"theta_deg", l->theta_deg},
                          {"source", w->source},
                          {"landed_on", sim::to_string(w->result.label)},
                          {"ball_held", w->result.ball_held},
                          {"lifted_fraction", w->result.lifted_fraction}});
    j["candidates"] = tried;
    j["labels_ranked"] = ranked;
    j["status"] = ranked.empty() ? "no candidate succeeded: no session written" : "ok";
    if (!ranked.empty()) {
      Session s;
      s.index = k;
      s.frames.push_back(data_frame(frame.color_bgr, frame.depth_m));
      s.labels.push_back({ranked[0]["u_px"].get<double>(), ranked[0]["v_px"].get<double>(),
                          ranked[0]["theta_deg"].get<double>()});
      write_session(c.out_dir, s);
      if (c.full_frames)
        cv::imwrite((fs::path(c.out_dir) / ("full_" + std::to_string(k) + ".png")).string(),
                    frame.color_bgr);
    }
    // The sample's files are written again on a rerun; only now is it done (kill point between).
    if (kill_point("dataset_sample")) kill_self();
    write_file_atomically(labels_path.string(),
                          j.dump(2) + "\n");  // last and whole: marks the sample done
    out.push_back(res);
    if (progress) progress(k + 1, c.n, res);
  }
  return out;
}

}  // namespace clearbag::trials

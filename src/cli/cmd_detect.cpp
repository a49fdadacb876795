// clearbag detect: run a grasp planner on image files, on a data set in the paper's npy format, or
// on a synthetic example frame the repo draws itself. (Owned by the vision module.)
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/io/image_io.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/overlay.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "commands.hpp"
#include "system_config.hpp"
#ifdef CLEARBAG_HAVE_ROS
#include "clearbag/ros/bag_camera.hpp"
#endif

namespace clearbag::cli {

using planners::make_planner;
using planners::planner_names;
using planners::PlannerOptions;

namespace {
namespace fs = std::filesystem;

struct DetectOptions {
  PlannerOptions planner;
  std::string config_path;  ///< --config: the system configuration file
  std::string rgb_path, depth_path, dataset_dir, sessions, overlay_path, overlay_dir, bag_path;
  std::string bag_depth_topic = "/camera/aligned_depth_to_color/image_raw";
  std::string camera = "auto";
  std::string example_dir = "out/detect_example";
  bool example = false;
  bool json = false;
  bool print_config = false;
};

vision::PaperFrameKind frame_kind(const std::string& camera) {
  if (camera == "auto") return vision::PaperFrameKind::kAuto;
  if (camera == "full") return vision::PaperFrameKind::kFull;
  if (camera == "data") return vision::PaperFrameKind::kData;
  throw InputError("--camera " + camera + ": expected auto, full, data or none");
}

void attach_camera(RgbdFrame& frame, const std::string& camera) {
  if (camera == "none") return;
  frame.camera_model = std::make_shared<ScaleShiftCameraModel>(
      vision::paper_camera_for_image(frame.width(), frame.height(), frame_kind(camera)));
}

nlohmann::json result_json(const PlanResult& r, const std::string& planner) {
  nlohmann::json j;
  j["status"] = r.found() ? "ok" : r.no_grasp_reason;
  j["planner"] = planner;
  j["u"] = nullptr;
  j["v"] = nullptr;
  j["theta"] = nullptr;
  if (!r.found()) return j;
  const GraspProposal& b = r.best();
  j["u"] = b.uv_px.x();
  j["v"] = b.uv_px.y();
  j["theta"] = b.theta_image_rad;
  if (b.score) j["score"] = *b.score;
  if (b.pose) {
    j["p_WG"] = {b.pose->p_WG.x(), b.pose->p_WG.y(), b.pose->p_WG.z()};
    j["theta_W"] = b.pose->theta_rad;
  }
  nlohmann::json all = nlohmann::json::array();
  for (const auto& p : r.proposals) {
    nlohmann::json q{{"u", p.uv_px.x()}, {"v", p.uv_px.y()}, {"theta", p.theta_image_rad}};
    if (p.score) q["score"] = *p.score;
    all.push_back(q);
  }
  j["proposals"] = all;
  return j;
}

std::string result_text(const PlanResult& r) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3);
  if (!r.found()) {
    os << "no grasp: " << r.no_grasp_reason;
    return os.str();
  }
  const GraspProposal& b = r.best();
  os << "grasp at (u, v) = (" << std::setprecision(1) << b.uv_px.x() << ", " << b.uv_px.y()
     << ") px, theta " << std::setprecision(3) << b.theta_image_rad << " rad ("
     << std::setprecision(1) << rad_to_deg(b.theta_image_rad) << " deg on screen)";
  if (b.pose)
    os << std::setprecision(4) << "; p_WG = (" << b.pose->p_WG.x() << ", " << b.pose->p_WG.y()
       << ", " << b.pose->p_WG.z() << ") m, yaw " << std::setprecision(3) << b.pose->theta_rad
       << " rad";
  os << " [" << r.proposals.size() << " proposal" << (r.proposals.size() == 1 ? "" : "s") << "]";
  return os.str();
}

cv::Mat overlay_for(GraspPlanner& planner, const RgbdFrame& frame, const PlanResult& r) {
  if (auto* c = dynamic_cast<vision::ClassicalPlannerBase*>(&planner))
    return vision::draw_overlay(frame.color_bgr, c->last_detection());
  return vision::draw_proposals_overlay(frame.color_bgr, r, 0.05 * frame.width());
}

// One frame from files: plan, print, overlay. Returns the exit code.
int detect_files(const DetectOptions& o, GraspPlanner& planner) {
  RgbdFrame frame = read_frame(o.rgb_path, o.depth_path);
  validate_frame(frame, o.depth_path.empty() ? o.rgb_path : o.rgb_path + " + " + o.depth_path);
  attach_camera(frame, o.camera);
  const PlanResult r = planner.plan(frame);
  if (!o.overlay_path.empty()) write_image(o.overlay_path, overlay_for(planner, frame, r));
  if (o.json) {
    nlohmann::json j = result_json(r, planner.name());
    j["rgb"] = o.rgb_path;
    if (!o.depth_path.empty()) j["depth"] = o.depth_path;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << o.rgb_path << ": " << result_text(r) << "\n";
  }
  return r.found() ? kExitOk : kExitNoGrasp;
}

// Every frame of a data set, one JSON line each; a summary on stderr.
int detect_dataset(const DetectOptions& o, GraspPlanner& planner) {
  const std::vector<int> indices =
      o.sessions.empty() ? std::vector<int>{} : parse_index_list(o.sessions);
  const std::vector<int> ks = indices.empty() ? list_sessions(o.dataset_dir) : indices;
  if (ks.empty()) throw InputError(o.dataset_dir + ": no sessions (no rgb_frames_K.npy files)");
  int frames = 0, found = 0;
  std::map<std::string, int> reasons;
  for (int k : ks) {
    Session s = read_session(o.dataset_dir, k, /*require_labels=*/false);
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      RgbdFrame& f = s.frames[i];
      attach_camera(f, o.camera);
      const PlanResult r = planner.plan(f);
      ++frames;
      if (r.found())
        ++found;
      else
        ++reasons[r.no_grasp_reason];
      nlohmann::json j = result_json(r, planner.name());
      j["session"] = k;
      j["frame"] = i;
      if (!s.labels.empty())
        j["label"] = {
            {"u", s.labels[i].u_px}, {"v", s.labels[i].v_px}, {"theta_deg", s.labels[i].theta_deg}};
      std::cout << j.dump() << "\n";
      if (!o.overlay_dir.empty())
        write_image((fs::path(o.overlay_dir) /
                     ("session_" + std::to_string(k) + "_frame_" + std::to_string(i) + ".png"))
                        .string(),
                    overlay_for(planner, f, r));
    }
  }
  std::cerr << "clearbag detect: " << frames << " frames, grasp found in " << found;
  for (const auto& [reason, n] : reasons) std::cerr << ", " << reason << " " << n;
  std::cerr << "\n";
  return found > 0 ? kExitOk : kExitNoGrasp;
}

#ifdef CLEARBAG_HAVE_ROS
// The camera topics of a rosbag, one JSON line per frame (module ros); a summary on stderr.
int detect_bag(const DetectOptions& o, GraspPlanner& planner) {
  clearbag::ros::RosCameraConfig topics;
  topics.depth_topic = o.bag_depth_topic;
  const auto summary = clearbag::ros::detect_bag(
      o.bag_path, planner, topics, [&](RgbdFrame& f) { attach_camera(f, o.camera); },
      [&](const RgbdFrame& f, const PlanResult& r, std::size_t i) {
        nlohmann::json j = result_json(r, planner.name());
        j["frame"] = i;
        j["stamp"] = f.stamp_s;
        std::cout << j.dump() << "\n";
      });
  std::cerr << "clearbag detect: " << o.bag_path << ": " << summary.frames
            << " frames, grasp found in " << summary.found;
  for (const auto& [reason, n] : summary.no_grasp) std::cerr << ", " << reason << " " << n;
  std::cerr << "; unsynchronised " << summary.camera.unsynced << ", invalid "
            << summary.camera.invalid << "\n";
  if (summary.frames == 0) throw InputError(o.bag_path + ": no colour+depth pair within 0.02 s");
  return summary.found > 0 ? kExitOk : kExitNoGrasp;
}
#endif

// Draws the synthetic example, writes it as files and runs detect on those files.
int detect_example(DetectOptions o, GraspPlanner& planner) {
  const RgbdFrame f = vision::draw_synthetic_frame(vision::SyntheticScene{});
  const fs::path dir(o.example_dir);
  o.rgb_path = (dir / "color.png").string();
  o.depth_path = (dir / "depth.png").string();
  if (o.overlay_path.empty()) o.overlay_path = (dir / "overlay.png").string();
  write_image(o.rgb_path, f.color_bgr);
  write_image(o.depth_path, depth_m_to_mm(f.depth_m));
  o.json = true;  // the example always prints its JSON line; the note goes to stderr
  const int code = detect_files(o, planner);
  std::cerr << "wrote " << o.rgb_path << ", " << o.depth_path << " and " << o.overlay_path
            << "; the same as: clearbag detect --rgb " << o.rgb_path << " --depth " << o.depth_path
            << " --planner " << o.planner.name << " --overlay " << o.overlay_path << " --json\n";
  return code;
}
}  // namespace

void add_detect_command(CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  std::string planners;
  for (const auto& [name, description] : planner_names())
    planners += "\n  " + name + ": " + description;
  auto* cmd = app.add_subcommand(
      "detect",
      "Find grasps in RGB-D frames: image files (--rgb), a data set in the paper's npy format "
      "(--dataset) or the synthetic example (--example). Exit 0 grasp found, 1 no grasp, 2 bad "
      "input.");
  auto* rgb = cmd->add_option("--rgb", o->rgb_path, "Colour image (PNG or JPEG)");
  cmd->add_option("--depth", o->depth_path,
                  "Depth image: 16-bit PNG in millimetres, 0 = no reading")
      ->needs(rgb);
  auto* dataset = cmd->add_option("--dataset", o->dataset_dir,
                                  "Folder in the paper's npy format: one JSON line per frame");
  cmd->add_option("--sessions", o->sessions,
                  "With --dataset: sessions to run, e.g. 0-2,5 (default all)")
      ->needs(dataset);
  auto* example =
      cmd->add_flag("--example", o->example,
                    "Draw the synthetic bag-and-ball frame, write color.png, depth.png and "
                    "overlay.png to --example-dir, detect on them and print the JSON");
  cmd->add_option("--example-dir", o->example_dir,
                  "Where --example writes (default out/detect_example)")
      ->needs(example);
  cmd->add_option("--planner", o->planner.name, "Planner (default classical):" + planners);
  cmd->add_option("--model", o->planner.model_path, "Model weights, for learned planners");
  add_config_option(cmd, o->config_path);
  cmd->add_option("--planner-config", o->planner.config_path,
                  "JSON file of the planner's own parameters (docs/vision.md; missing keys keep "
                  "defaults), in place of the --config file's planners section");
  cmd->add_option("--camera", o->camera,
                  "Pixel-to-workspace mapping: auto (64x36 = the paper's data frame, else its full "
                  "frame scaled to the image), full, data, none")
      ->check(CLI::IsMember({"auto", "full", "data", "none"}));
  cmd->add_option("--overlay", o->overlay_path, "Write the overlay image here (PNG)");
  cmd->add_option("--overlay-dir", o->overlay_dir,
                  "With --dataset: write one overlay per frame here")
      ->needs(dataset);
#ifdef CLEARBAG_HAVE_ROS
  auto* bag =
      cmd->add_option("--bag", o->bag_path,
                      "rosbag with /camera/color/image_raw + depth (--depth-topic): one JSON "
                      "line per frame (module ros)");
  bag->excludes(rgb)->excludes(dataset)->excludes(example);
  cmd->add_option(
         "--depth-topic", o->bag_depth_topic,
         "With --bag: the depth topic (the paper's recordings: /camera/depth/image_rect_raw)")
      ->needs(bag);
#endif
  cmd->add_flag("--json", o->json, "Print JSON (status, u, v, theta, p_WG, ...) instead of text");
  cmd->add_flag(
      "--print-config", o->print_config,
      "Print the classical planners' parameters as JSON (the --planner-config format) and exit");
  rgb->excludes(dataset)->excludes(example);
  dataset->excludes(example);
  cmd->callback([o] {
    const SystemConfig system = load_system_config(o->config_path);
    if (!o->config_path.empty()) o->planner.settings = system.planner_settings();
    if (o->print_config) {
      const vision::ClassicalConfig c = o->planner.config_path.empty()
                                            ? system.classical
                                            : vision::load_classical_config(o->planner.config_path);
      std::cout << vision::to_json(c).dump(2) << "\n";
      return;
    }
    const int sources = (!o->rgb_path.empty()) + (!o->dataset_dir.empty()) + (o->example ? 1 : 0) +
                        (!o->bag_path.empty());
    if (sources != 1)
      throw InputError(
          "detect: give exactly one of --rgb FILE, --dataset DIR, --example, --bag FILE (ros "
          "builds)");
    if (!o->overlay_path.empty() && !o->dataset_dir.empty())
      throw InputError("--overlay: with --dataset use --overlay-dir DIR");
    std::unique_ptr<GraspPlanner> planner = make_planner(o->planner);
    if (o->example)
      exit_code() = detect_example(*o, *planner);
#ifdef CLEARBAG_HAVE_ROS
    else if (!o->bag_path.empty())
      exit_code() = detect_bag(*o, *planner);
#endif
    else if (!o->dataset_dir.empty())
      exit_code() = detect_dataset(*o, *planner);
    else
      exit_code() = detect_files(*o, *planner);
  });
}

}  // namespace clearbag::cli

// clearbag calibrate: camera-to-robot calibration (docs/calibration.md).
//
//   calibrate hand-eye --folder DIR [--output camera_pose.json] [--json]   recorded views
//   calibrate hand-eye --sim --poses 15 --seed S [--json] [--save DIR]    the simulated scene
//   calibrate board --output board.png                                     the board to print
//   calibrate hover --pixel U V --camera-pose FILE                         the hover check on the
//                                                                          kinematic robot
// Exit codes: 0 ok; 2 bad input; 3 the calibration or the hover move failed.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clearbag/calib/camera_pose_file.hpp"
#include "clearbag/calib/charuco.hpp"
#include "clearbag/calib/hand_eye.hpp"
#include "clearbag/calib/tool_moves.hpp"
#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "commands.hpp"
#ifdef CLEARBAG_HAVE_CALIB_SIM
#include "clearbag/calib/sim_hand_eye.hpp"
#endif

namespace clearbag::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct HandEyeOptions {
  std::string folder, output, save;
  bool sim = false, json_out = false, refine = false;
  int poses = 15, width = 1280, height = 720;
  std::uint64_t seed = 0;
  double arm_noise_mm = 0.0, arm_noise_deg = 0.0;
};

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Isometry3d pose_from_json(const json& v, const std::string& what) {
  calib::CameraPose p = calib::camera_pose_from_json(
      json{{"p_WC_m", v.at("p_WE_m")}, {"quaternion_WC_wxyz", v.at("quaternion_WE_wxyz")}}, what);
  return p.X_WC;
}

json intrinsics_json(const PinholeIntrinsics& K) {
  return {{"K", {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0}},
          {"D", std::vector<double>(K.distortion.begin(), K.distortion.end())},
          {"width", K.width},
          {"height", K.height}};
}

PinholeIntrinsics intrinsics_from_json(const json& j, const std::string& what) {
  PinholeIntrinsics K;
  try {
    const auto k = j.at("K").get<std::vector<double>>();
    if (k.size() != 9) throw InputError(what + ": camera_info K must have 9 entries");
    K.fx = k[0];
    K.cx = k[2];
    K.fy = k[4];
    K.cy = k[5];
    K.width = j.at("width").get<int>();
    K.height = j.at("height").get<int>();
    if (j.contains("D")) {
      const auto d = j.at("D").get<std::vector<double>>();
      if (d.size() > 5)
        throw InputError(what + ": camera_info D: at most 5 coefficients (plumb_bob)");
      for (std::size_t i = 0; i < d.size(); ++i) K.distortion[i] = d[i];
    }
  } catch (const json::exception& e) {
    throw InputError(what + ": camera_info: " + e.what());
  }
  K.validate();
  return K;
}

// The folder form: DIR/views.json names the images and the arm pose of each (a tool pose, or the
// joint angles, from which the flange pose right_hand comes by the kinematics).
struct FolderViews {
  PinholeIntrinsics K;
  calib::CharucoBoardSpec board;
  std::string camera_frame = "camera_color_optical_frame";
  std::vector<calib::HandEyeSample> samples;
};

FolderViews read_folder(const std::string& dir) {
  const std::string index = (fs::path(dir) / "views.json").string();
  std::ifstream in(index);
  if (!in) throw InputError(index + ": cannot be opened");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(index + ": not JSON (" + e.what() + ")");
  }
  FolderViews out;
  out.K = intrinsics_from_json(j.at("camera_info"), index);
  if (j["camera_info"].contains("frame_id")) out.camera_frame = j["camera_info"]["frame_id"];
  if (j.contains("board")) {
    const json& b = j["board"];
    out.board.squares_x = b.value("squares_x", out.board.squares_x);
    out.board.squares_y = b.value("squares_y", out.board.squares_y);
    out.board.square_m = b.value("square_m", out.board.square_m);
    out.board.marker_m = b.value("marker_m", out.board.marker_m);
  }
  out.board.validate();
  const control::ArmModel arm(clearbag::sawyer_description(0.0));  // tool length 0: E = the flange
  for (const json& v : j.at("views")) {
    const std::string image = v.at("image").get<std::string>();
    const std::string what = index + " view " + image;
    calib::HandEyeSample s;
    s.name = image;
    if (v.contains("q_rad")) {
      const auto q = v["q_rad"].get<std::vector<double>>();
      if (q.size() != kArmDof) throw InputError(what + ": q_rad must have 7 joint angles");
      s.X_WE = control::tool_pose(arm, Eigen::Map<const JointVector>(q.data()));
    } else {
      s.X_WE = pose_from_json(v, what);
    }
    const cv::Mat img = cv::imread((fs::path(dir) / image).string(), cv::IMREAD_COLOR);
    if (img.empty()) throw InputError(what + ": the image cannot be read");
    if (img.cols != out.K.width || img.rows != out.K.height)
      throw InputError(what + ": the image is not the camera_info's size");
    if (auto obs = calib::detect_charuco(img, out.board, out.K)) s.board = *obs;
    out.samples.push_back(s);
  }
  return out;
}

json report_json(const calib::HandEyeResult& r) {
  json views = json::array();
  for (const auto& v : r.views)
    views.push_back({{"name", v.name},
                     {"corners", v.corners},
                     {"used", v.used},
                     {"reprojection_rms_px", v.reprojection_rms_px},
                     {"position_consistency_m", v.position_error_m},
                     {"rotation_consistency_rad", v.rotation_error_rad}});
  return {{"status", calib::to_string(r.status)},
          {"message", r.message},
          {"views_used", r.views_used},
          {"reprojection_rms_px", r.reprojection_rms_px},
          {"iterations", r.iterations},
          {"p_EB_m", vec(r.X_EB.translation())},
          {"views", views}};
}

void print_text(const calib::HandEyeResult& r) {
  std::printf("hand-eye: %s, %d views used, reprojection RMS %.3f px\n", calib::to_string(r.status),
              r.views_used, r.reprojection_rms_px);
  for (const auto& v : r.views)
    std::printf("  %-24s corners %3d %s  reproj %.3f px  pose consistency %.2f mm %.3f deg\n",
                v.name.c_str(), v.corners, v.used ? "used" : "left out", v.reprojection_rms_px,
                1e3 * v.position_error_m, v.rotation_error_rad * 180 / M_PI);
  const Eigen::Vector3d p = r.X_WC.translation(), rpy = calib::rpy_from_rotation(r.X_WC.linear());
  std::printf("X_WC: p = (%.4f, %.4f, %.4f) m, rpy = (%.4f, %.4f, %.4f) rad\n", p.x(), p.y(), p.z(),
              rpy.x(), rpy.y(), rpy.z());
}

int run_hand_eye(const HandEyeOptions& o) {
  if (o.sim == !o.folder.empty())
    throw InputError("calibrate hand-eye: give either --folder DIR or --sim");
  PinholeIntrinsics K;
  std::vector<calib::HandEyeSample> samples;
  std::string camera_frame = "camera_color_optical_frame";
  json truth;
  Eigen::Isometry3d X_WC_true = Eigen::Isometry3d::Identity();
  if (!o.folder.empty()) {
    FolderViews f = read_folder(o.folder);
    K = f.K;
    samples = std::move(f.samples);
    camera_frame = f.camera_frame;
  } else {
#ifdef CLEARBAG_HAVE_CALIB_SIM
    calib::SimHandEyeConfig cfg;
    cfg.poses = o.poses;
    cfg.seed = o.seed;
    cfg.width_px = o.width;
    cfg.height_px = o.height;
    cfg.arm_pose_noise_m = 1e-3 * o.arm_noise_mm;
    cfg.arm_pose_noise_rad = o.arm_noise_deg * M_PI / 180;
    const calib::SimHandEyeViews v = calib::render_hand_eye_views(cfg);
    K = v.K;
    json index = {{"camera_info", intrinsics_json(K)},
                  {"board",
                   {{"squares_x", cfg.board.squares_x},
                    {"squares_y", cfg.board.squares_y},
                    {"square_m", cfg.board.square_m},
                    {"marker_m", cfg.board.marker_m}}},
                  {"views", json::array()}};
    if (!o.save.empty()) fs::create_directories(o.save);
    for (std::size_t i = 0; i < v.images.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "view_%02zu.png", i);
      calib::HandEyeSample s;
      s.name = name;
      s.X_WE = v.X_WE[i];
      if (auto obs = calib::detect_charuco(v.images[i], cfg.board, K)) s.board = *obs;
      samples.push_back(s);
      if (!o.save.empty()) {
        cv::imwrite((fs::path(o.save) / name).string(), v.images[i]);
        const Eigen::Quaterniond q(v.X_WE[i].linear());
        index["views"].push_back({{"image", name},
                                  {"p_WE_m", vec(v.X_WE[i].translation())},
                                  {"quaternion_WE_wxyz", {q.w(), q.x(), q.y(), q.z()}}});
      }
    }
    if (!o.save.empty()) std::ofstream(fs::path(o.save) / "views.json") << index.dump(2) << "\n";
    X_WC_true = v.X_WC_true;
    truth = {{"X_WC_true", calib::camera_pose_to_json({v.X_WC_true})},
             {"nominal_offset_m", calib::position_distance_m(v.X_WC_true, v.X_WC_nominal)},
             {"nominal_offset_rad", calib::rotation_distance_rad(v.X_WC_true, v.X_WC_nominal)}};
#else
    throw InputError("calibrate hand-eye --sim: this build has no simulator or no OpenCV aruco");
#endif
  }
  calib::HandEyeOptions solver;
  solver.refine_reprojection = o.refine;
  const calib::HandEyeResult r = calib::solve_eye_to_hand(K, samples, solver);
  json out = report_json(r);
  out["poses"] = samples.size();
  if (r.ok()) out["X_WC"] = calib::camera_pose_to_json({r.X_WC, "base", camera_frame});
  if (!truth.is_null()) {
    out["seed"] = o.seed;
    out["position_error_m"] = calib::position_distance_m(r.X_WC, X_WC_true);
    out["rotation_error_rad"] = calib::rotation_distance_rad(r.X_WC, X_WC_true);
    out["closed_form_position_error_m"] = calib::position_distance_m(r.X_WC_closed_form, X_WC_true);
    out["closed_form_rotation_error_rad"] =
        calib::rotation_distance_rad(r.X_WC_closed_form, X_WC_true);
    out["camera_offset_from_nominal_m"] = truth["nominal_offset_m"];
    out["camera_offset_from_nominal_rad"] = truth["nominal_offset_rad"];
    out["X_WC_true"] = truth["X_WC_true"];
  }
  if (r.ok() && !o.output.empty()) {
    json details = report_json(r);
    details["poses"] = samples.size();
    calib::write_camera_pose_file(o.output, {r.X_WC, "base", camera_frame}, details);
  }
  if (o.json_out) {
    std::cout << out.dump() << "\n";
  } else {
    print_text(r);
    if (out.contains("position_error_m"))
      std::printf("against the true pose: %.3f mm, %.4f deg\n",
                  1e3 * out["position_error_m"].get<double>(),
                  out["rotation_error_rad"].get<double>() * 180 / M_PI);
    if (!o.output.empty() && r.ok()) std::printf("wrote %s\n", o.output.c_str());
  }
  if (!r.ok()) std::fprintf(stderr, "calibrate hand-eye: %s\n", r.message.c_str());
  return r.ok() ? kExitOk : kExitFailure;
}

struct HoverOptions {
  std::vector<double> pixel;
  std::string camera_pose, intrinsics;
  double table_z_m = -0.015, height_m = 0.05, tool_length_m = clearbag::kDefaultToolLengthM;
  double velocity_scale = 0.3;
  bool json_out = false;
};

int run_hover(const HoverOptions& o) {
  if (o.pixel.size() != 2) throw InputError("calibrate hover: --pixel takes U V");
  std::ifstream in(o.intrinsics);
  if (!in) throw InputError("calibrate hover: --intrinsics " + o.intrinsics + " cannot be opened");
  json ij;
  try {
    in >> ij;
  } catch (const json::exception& e) {
    throw InputError("calibrate hover: --intrinsics " + o.intrinsics + ": not JSON");
  }
  const PinholeIntrinsics K =
      intrinsics_from_json(ij.contains("camera_info") ? ij["camera_info"] : ij, o.intrinsics);
  const calib::CameraPose cam = calib::read_camera_pose_file(o.camera_pose);
  const PinholeCameraModel model(K, cam.X_WC, o.table_z_m);
  const clearbag::RobotDescription desc = clearbag::sawyer_description(o.tool_length_m);
  const control::ArmModel arm(desc);
  control::KinematicRobot robot(arm, arm.q_neutral);
  const Eigen::Vector2d uv(o.pixel[0], o.pixel[1]);
  const auto goal = calib::hover_pose(model, uv, o.table_z_m, o.height_m,
                                      control::tool_pose(arm, arm.q_neutral).linear());
  if (!goal) throw InputError("calibrate hover: the pixel's ray does not meet the table plane");
  calib::ToolMoveOptions mo;
  mo.velocity_scale = o.velocity_scale;
  const calib::ToolMoveResult r = calib::move_tool_to(robot, arm, *goal, mo);
  const Eigen::Vector3d p_goal = goal->translation(), p = r.X_WE_final.translation();
  const json out = {{"reached", r.reached},
                    {"failure", r.failure},
                    {"pixel", {uv.x(), uv.y()}},
                    {"p_W_table_m", vec(p_goal - Eigen::Vector3d(0, 0, o.height_m))},
                    {"p_WE_goal_m", vec(p_goal)},
                    {"p_WE_final_m", vec(p)},
                    {"error_m", (p - p_goal).norm()},
                    {"duration_s", r.duration_s},
                    {"max_joint_speed_ratio", r.max_joint_speed_ratio}};
  if (o.json_out)
    std::cout << out.dump() << "\n";
  else
    std::printf(
        "hover over pixel (%.1f, %.1f): fingertips to (%.4f, %.4f, %.4f) m, %.2f mm off, %s\n",
        uv.x(), uv.y(), p_goal.x(), p_goal.y(), p_goal.z(), 1e3 * (p - p_goal).norm(),
        r.reached ? "reached" : r.failure.c_str());
  return r.reached ? kExitOk : kExitFailure;
}

template <class F>
void guarded(F&& f) {
  try {
    exit_code() = f();
  } catch (const InputError& e) {
    std::fprintf(stderr, "clearbag calibrate: %s\n", e.what());
    exit_code() = kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clearbag calibrate: %s\n", e.what());
    exit_code() = kExitFailure;
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  CLI::App* cal =
      app.add_subcommand("calibrate", "camera-to-robot calibration (docs/calibration.md)");
  cal->require_subcommand(1);

  auto he = std::make_shared<HandEyeOptions>();
  CLI::App* h = cal->add_subcommand("hand-eye",
                                    "eye-to-hand calibration with a ChArUco board held by the arm");
  h->add_option("--folder", he->folder, "recorded views: DIR/views.json + images");
  h->add_flag("--sim", he->sim, "render the views in the simulated calibration scene");
  h->add_option("--poses", he->poses, "sim: number of arm poses")->check(CLI::Range(3, 500));
  h->add_option("--seed", he->seed, "sim: seed of the camera offset, the poses and the noise");
  h->add_option("--width", he->width, "sim: image width [px]")->check(CLI::Range(64, 4096));
  h->add_option("--height", he->height, "sim: image height [px]")->check(CLI::Range(48, 4096));
  h->add_option("--arm-noise-mm", he->arm_noise_mm,
                "sim: sd of the reported arm position error [mm]")
      ->check(CLI::Range(0.0, 50.0));
  h->add_option("--arm-noise-deg", he->arm_noise_deg,
                "sim: sd of the reported arm rotation error [deg]")
      ->check(CLI::Range(0.0, 10.0));
  h->add_option("--save", he->save, "sim: also write the views as a folder (views.json + images)");
  h->add_flag(
      "--refine", he->refine,
      "refine by the reprojection error (treats the arm poses as exact; docs/calibration.md)");
  h->add_option("--output", he->output,
                "write the camera pose X_WC (JSON, camera_model/pose_file)");
  h->add_flag("--json", he->json_out, "one JSON line");
  h->callback([he] { guarded([&] { return run_hand_eye(*he); }); });

  auto board_out = std::make_shared<std::string>();
  auto board_px = std::make_shared<int>(200);
  CLI::App* b = cal->add_subcommand(
      "board", "draw the ChArUco board (7x5 squares of 25 mm, DICT_5X5_100) to print");
  b->add_option("--output", *board_out, "PNG file")->required();
  b->add_option("--px-per-square", *board_px, "pixels per square")->check(CLI::Range(20, 2000));
  b->callback([board_out, board_px] {
    guarded([&] {
      if (!cv::imwrite(*board_out, calib::draw_charuco_board({}, *board_px)))
        throw InputError("cannot write " + *board_out);
      std::printf("wrote %s: print it so that a square measures 25.0 mm (check with a ruler)\n",
                  board_out->c_str());
      return int(kExitOk);
    });
  });

  auto ho = std::make_shared<HoverOptions>();
  CLI::App* hv = cal->add_subcommand(
      "hover", "move the fingertips above the table point a pixel shows (kinematic robot)");
  hv->add_option("--pixel", ho->pixel, "U V [px]")->expected(2)->required();
  hv->add_option("--camera-pose", ho->camera_pose, "camera pose file (calibrate hand-eye --output)")
      ->required();
  hv->add_option("--intrinsics", ho->intrinsics,
                 "JSON with camera_info K, D, width, height (e.g. a views.json)")
      ->required();
  hv->add_option("--table-z", ho->table_z_m, "table plane height z_W [m]");
  hv->add_option("--height", ho->height_m, "fingertips above the table point [m]")
      ->check(CLI::Range(0.02, 0.5));
  hv->add_option("--tool-length", ho->tool_length_m, "flange to fingertip centre [m]")
      ->check(CLI::Range(0.0, 0.5));
  hv->add_option("--velocity-scale", ho->velocity_scale, "share of the joint speed limits")
      ->check(CLI::Range(0.01, 1.0));
  hv->add_flag("--json", ho->json_out, "one JSON line");
  hv->callback([ho] { guarded([&] { return run_hover(*ho); }); });
}

}  // namespace clearbag::cli

// Writes the fuzz targets' seed inputs with the project's own writers (npy::write,
// write_session, write_image, serialize_model_file, the configs' to_json, SimState::save, the
// trial records' to_json, the ROS conversions' *_to_message): one folder per target under the
// given root. Usage: clearbag_fuzz_corpus ROOT   (scripts/make_fuzz_corpus.sh).
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "clearbag/control/control_config_json.hpp"
#include "clearbag/io/image_io.hpp"
#include "clearbag/io/npy.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/model_file.hpp"
#include "clearbag/sim/sim_state.hpp"
#include "clearbag/trials/outcome.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/classical_config.hpp"
#include "fuzz_util.hpp"
#ifdef CLEARBAG_FUZZ_HAVE_ROS
#include "clearbag/ros/conversions.hpp"
#include "ros_codec.hpp"
#endif

using namespace clearbag;
namespace fs = std::filesystem;
#ifdef CLEARBAG_FUZZ_HAVE_ROS
namespace cbros = clearbag::ros;
#endif

namespace {
fs::path root;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(root / target);
  std::ofstream((root / target / name).string(), std::ios::binary) << bytes;
}
std::string slurp(const fs::path& p) { return fuzz::read_file(p.string()); }
fs::path tmp(const std::string& name) { return fuzz::scratch_dir() / name; }

// A small frame: a grey gradient with a bright square, depth a slope with a hole.
RgbdFrame small_frame(int w, int h, int seed) {
  RgbdFrame f;
  f.color_bgr = cv::Mat(h, w, CV_8UC3);
  f.depth_m = cv::Mat(h, w, CV_32FC1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      f.color_bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(uchar(4 * c + seed), uchar(6 * r), uchar(90));
      f.depth_m.at<float>(r, c) = (r == 1 && c == 2) ? 0.f : 0.001f * float(600 + 3 * r + c);
    }
  cv::rectangle(f.color_bgr, cv::Rect(w / 3, h / 3, w / 3 + 1, h / 3 + 1),
                cv::Scalar(250, 250, 250), -1);
  return f;
}

void npy_seeds() {
  npy::Array u8{npy::DType::kUint8, {2, 3, 4, 3}, std::vector<std::uint8_t>(72)};
  for (std::size_t i = 0; i < u8.bytes.size(); ++i) u8.bytes[i] = std::uint8_t(i * 7);
  npy::Array f8{npy::DType::kFloat64, {4, 3}, std::vector<std::uint8_t>(96)};
  for (int i = 0; i < 12; ++i) f8.data<double>()[i] = 0.5 * i - 1.0;
  npy::Array u2{npy::DType::kUint16, {3, 5}, std::vector<std::uint8_t>(30, 0x12)};
  npy::Array f4{npy::DType::kFloat32, {6}, std::vector<std::uint8_t>(24, 0)};
  const std::pair<const char*, npy::Array*> arrays[] = {
      {"u1_2x3x4x3", &u8}, {"f8_4x3", &f8}, {"u2_3x5", &u2}, {"f4_6", &f4}};
  for (const auto& [name, a] : arrays) {
    npy::write(tmp("seed.npy").string(), *a);
    put("fuzz_npy", std::string("seed-") + name + ".npy", slurp(tmp("seed.npy")));
  }
}

void dataset_seeds() {
  for (int with_labels = 0; with_labels < 2; ++with_labels) {
    Session s;
    s.index = 0;
    for (int i = 0; i < 2; ++i) s.frames.push_back(small_frame(8, 5, 30 * i));
    if (with_labels) s.labels = {{3.5, 2.0, 45.0}, {1.0, 4.5, 170.0}};
    const fs::path dir = tmp("session_seed");
    fs::remove_all(dir);
    write_session(dir.string(), s);
    const std::string labels = with_labels ? slurp(dir / "grasp_targets_0.npy") : "";
    put("fuzz_paper_dataset", with_labels ? "seed-labelled" : "seed-unlabelled",
        fuzz::pack<3>(
            {slurp(dir / "rgb_frames_0.npy"), slurp(dir / "depth_frames_0.npy"), labels}));
  }
}

void image_seeds() {
  const RgbdFrame f = small_frame(9, 6, 0);
  write_image(tmp("c.png").string(), f.color_bgr);
  write_image(tmp("d.png").string(), depth_m_to_mm(f.depth_m));
  write_image(tmp("c.jpg").string(), f.color_bgr);
  cv::Mat grey;
  cv::cvtColor(f.color_bgr, grey, cv::COLOR_BGR2GRAY);
  write_image(tmp("g.png").string(), grey);
  put("fuzz_rgbd_image", "seed-png-colour-and-depth",
      fuzz::pack<2>({slurp(tmp("c.png")), slurp(tmp("d.png"))}));
  put("fuzz_rgbd_image", "seed-jpeg-colour-only", fuzz::pack<2>({slurp(tmp("c.jpg")), ""}));
  put("fuzz_rgbd_image", "seed-grey-png-and-depth",
      fuzz::pack<2>({slurp(tmp("g.png")), slurp(tmp("d.png"))}));
}

void model_seeds() {
  // The metadata of a trained model with a stand-in for LibTorch's weights archive (this target
  // parses the layer before LibTorch; the weights are opaque bytes to it).
  learn::ModelFile f;
  f.version = 1;
  f.info.train_sessions = {0, 1, 2};
  f.info.val_sessions = {3};
  f.info.data_dir = "../shared/data/real_bags";
  f.info.epochs = 20;
  f.info.best_epoch = 17;
  f.info.best_val_loss = 0.125;
  f.info.train_label_mean = {31.5, 17.25, 88.0};
  f.weights = "PK-weights-stand-in";
  put("fuzz_model_file", "seed-v1-heatmap.cbm", learn::serialize_model_file(f));
  f.version = 2;
  f.info.ensemble_seeds = {2, 3};
  put("fuzz_model_file", "seed-v2-ensemble.cbm", learn::serialize_model_file(f));
  f.version = 1;
  f.info.ensemble_seeds.clear();
  f.info.architecture = learn::Architecture::kPaper;
  f.info.config.architecture = learn::Architecture::kPaper;
  f.info.best_val_loss = std::nan("");
  put("fuzz_model_file", "seed-v1-paper.cbm", learn::serialize_model_file(f));
}

void config_seeds() {
  put("fuzz_classical_config", "seed-defaults.json",
      vision::to_json(vision::ClassicalConfig{}).dump(2));
  put("fuzz_classical_config", "seed-partial.json", R"({"depth_min_valid_m": 0.3})");
  put("fuzz_border_config", "seed-defaults.json", vision::to_json(vision::BorderConfig{}).dump(2));
  put("fuzz_control_config", "seed-defaults.json",
      control::to_json(control::ControlConfig{}).dump(2));
  put("fuzz_control_config", "seed-partial.json", R"({"tool_length_m": 0.1, "executor": {}})");
}

void sim_state_seeds() {
  sim::SimState s;
  s.time_s = 1.25;
  s.qpos = {0.1, -0.2, 0.3, 1.0, 0.0, 0.0, 0.0};
  s.qvel = {0.0, 0.01, -0.01, 0.0, 0.0, 0.0};
  s.act = {};
  s.mocap_pos = {0.5, 0.1, 0.2};
  s.mocap_quat = {1, 0, 0, 0};
  s.ctrl = {0.02, 0.02};
  s.eq_active = {1, 0};
  s.eq_obj2id = {3, -1};
  s.eq_data = std::vector<double>(2 * 11, 0.5);
  s.tendon_range = {0.0, 0.01};
  s.qacc_warmstart = {0, 0, 0, 0, 0, 0};
  s.ball_radius_m = 0.03;
  s.gripper_target_m = 0.04;
  s.gripper_cmd_m = 0.04;
  s.gripper_force_n = 0;
  // Through the file, as the cache writes it (save), and straight from the bytes (to_bytes).
  s.save(tmp("seed.state").string());
  put("fuzz_sim_state", "seed-small.state", slurp(tmp("seed.state")));
  s.qpos.clear(), s.qvel.clear(), s.eq_data.clear(), s.qacc_warmstart.clear();
  s.qdot_cmd << 0.1, 0, 0, 0, 0, 0, -0.1;
  put("fuzz_sim_state", "seed-empty-arrays.state", s.to_bytes());
}

void trial_seeds() {
  trials::TrialOutcome a;
  a.spec = {"classical", trials::Tips::kTape, trials::Bag::kCrumpled, 7, trials::Fidelity::kPinch};
  a.success = true;
  a.grasp = GraspPose{{0.55, -0.02, -0.015}, 1.2};
  a.decide_time_s = 2.5;
  a.landed_on = "crease";
  a.wall_time_s = 41.0;
  a.details = {{"ridge_height_m", 0.012}};
  trials::TrialOutcome b;
  b.spec = {"learned", trials::Tips::kRubber, trials::Bag::kFlat, 3, trials::Fidelity::kFull};
  b.failure = trials::FailureMode::kNoGraspFound;
  const std::string lines = trials::to_json(a).dump() + "\n" + trials::to_json(b).dump() + "\n";
  put("fuzz_trial_records", "seed-two-records.jsonl", lines);
  put("fuzz_trial_records", "seed-torn-last-line.jsonl",
      lines + trials::to_json(a).dump().substr(0, 40));
  put("fuzz_trial_records", "seed-blank-line.jsonl", "\n" + trials::to_json(b).dump() + "\n\n");
}

#ifdef CLEARBAG_FUZZ_HAVE_ROS
void ros_seeds() {
  const RgbdFrame f = small_frame(6, 4, 10);
  PinholeIntrinsics K;
  K.fx = 610, K.fy = 611, K.cx = 3, K.cy = 2, K.width = 6, K.height = 4;
  JointState js;
  js.stamp_s = 12.5;
  js.q_rad << 0.1, -0.9, 0.2, 1.6, 0.0, 0.8, 3.3;
  js.qdot_rad_s << 0, 0.1, 0, 0, 0, -0.1, 0;
  auto jmsg = cbros::joint_state_to_message(js);
  jmsg.name.insert(jmsg.name.begin(), "head_pan");
  jmsg.position.insert(jmsg.position.begin(), 0.0);
  jmsg.velocity.insert(jmsg.velocity.begin(), 0.0);
  intera_core_msgs::IODeviceStatus io;
  io.device.name = "right_gripper";
  io.device.status.tag = "ready";
  intera_core_msgs::IODataStatus pos, force;
  pos.name = "position_response_m", pos.format = R"({"type":"float"})", pos.data = "[0.041]";
  force.name = "force_response_n", force.format = R"({"type":"float"})", force.data = "[3.5]";
  io.signals = {pos, force};
  auto enc = [](auto write, const auto& msg) {
    fuzz::Writer w;
    write(w, msg);
    return w.out;
  };
  auto img = [&](const cv::Mat& m) {
    return enc([](fuzz::Writer& w, const sensor_msgs::Image& x) { fuzz::write_image(w, x); },
               cbros::image_to_message(m, 12.5, "camera_color_optical_frame"));
  };
  const std::string info =
      enc([](fuzz::Writer& w, const sensor_msgs::CameraInfo& x) { fuzz::write_camera_info(w, x); },
          cbros::camera_info_to_message(K, 12.5, "camera_color_optical_frame"));
  const std::string joints =
      enc([](fuzz::Writer& w, const sensor_msgs::JointState& x) { fuzz::write_joint_state(w, x); },
          jmsg);
  const std::string status =
      enc([](fuzz::Writer& w,
             const intera_core_msgs::IODeviceStatus& x) { fuzz::write_io_status(w, x); },
          io);
  put("fuzz_ros_conversions", "seed-16uc1-depth",
      fuzz::pack<5>({img(f.color_bgr), img(depth_m_to_mm(f.depth_m)), info, joints, status}));
  put("fuzz_ros_conversions", "seed-32fc1-depth",
      fuzz::pack<5>({img(f.color_bgr), img(f.depth_m), info, joints, status}));
}
#endif
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: clearbag_fuzz_corpus ROOT (writes ROOT/<target>/seed-*)\n";
    return 2;
  }
  root = argv[1];
  npy_seeds();
  dataset_seeds();
  image_seeds();
  model_seeds();
  config_seeds();
  sim_state_seeds();
  trial_seeds();
#ifdef CLEARBAG_FUZZ_HAVE_ROS
  ros_seeds();
#endif
  fs::remove_all(fuzz::scratch_dir());
  std::cout << "seeds written under " << root.string() << "\n";
  return 0;
}

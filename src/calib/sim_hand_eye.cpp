#include "clearbag/calib/sim_hand_eye.hpp"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/egl_context.hpp"

namespace clearbag::calib {
namespace {

Eigen::Matrix3d small_rotation(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

std::string v3(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(17);
  os << v.x() << " " << v.y() << " " << v.z();
  return os.str();
}

// A scratch folder removed when it goes out of scope.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path =
        std::filesystem::temp_directory_path() / ("clearbag_handeye_" + std::to_string(::getpid()) +
                                                  "_" + std::to_string(std::random_device{}()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// The arm poses: the board centre at 0.30-0.45 m in front of the camera, within the middle of
// the view, facing it with a tilt of up to 35 deg about its in-plane axes and any turn up to
// 40 deg about its normal. X_CP: the plate frame P in C, z_P toward the camera.
Eigen::Isometry3d sample_plate_in_camera(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double z = 0.375 + 0.075 * U(rng);
  Eigen::Isometry3d X_CP = Eigen::Isometry3d::Identity();
  X_CP.translation() = Eigen::Vector3d(0.08 * z * U(rng), 0.05 * z * U(rng), z);
  const double tilt = 0.61 * std::sqrt(std::abs(U(rng))), dir = M_PI * U(rng), turn = 0.7 * U(rng);
  // Facing the camera: z_P = -z_C, then tilted about an in-plane axis and turned about the normal.
  const Eigen::Matrix3d facing =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d axis(std::cos(dir), std::sin(dir), 0.0);
  X_CP.linear() = Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * facing *
                  Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_CP;
}

}  // namespace

void SimHandEyeConfig::validate() const {
  if (poses < 3 || poses > 500) throw ConfigError("SimHandEyeConfig.poses must be in [3, 500]");
  if (width_px < 64 || height_px < 48)
    throw ConfigError("SimHandEyeConfig: image at least 64x48 px");
  if (!(camera_offset_m >= 0 && camera_offset_rad >= 0 && image_noise >= 0 &&
        arm_pose_noise_m >= 0 && arm_pose_noise_rad >= 0))
    throw ConfigError("SimHandEyeConfig: offsets and noise levels must be >= 0");
  board.validate();
}

std::string hand_eye_scene_mjcf(const SimHandEyeConfig& config, const PinholeIntrinsics& K,
                                const Eigen::Isometry3d& X_WC, const std::string& texture_png) {
  std::ostringstream x;
  x.precision(17);
  const double fovy_deg = 2.0 * std::atan(0.5 * K.height / K.fy) * 180.0 / M_PI;
  x << "<mujoco model=\"clearbag_hand_eye\">\n"
    << "<visual><global offwidth=\"" << K.width << "\" offheight=\"" << K.height << "\"/>"
    << "<quality offsamples=\"4\"/><map znear=\"0.01\" zfar=\"50\"/>"
    << "<headlight ambient=\"0.45 0.45 0.45\" diffuse=\"0.35 0.35 0.35\" specular=\"0 0 "
       "0\"/></visual>\n"
    << "<asset><texture name=\"board\" type=\"2d\" file=\"" << texture_png << "\"/>"
    << "<material name=\"board\" texture=\"board\" texrepeat=\"1 1\" texuniform=\"false\" "
       "specular=\"0\" "
       "shininess=\"0\" reflectance=\"0\"/></asset>\n"
    << "<worldbody>\n"
    << "<light directional=\"true\" pos=\"0 0 2\" dir=\"0.2 0.3 -1\" diffuse=\"0.3 0.3 0.3\" "
       "specular=\"0 0 0\"/>\n";
  // MuJoCo cameras look along -z with y up: x_mj = x_C, y_mj = -y_C.
  const Eigen::Vector3d xm = X_WC.linear().col(0), ym = -X_WC.linear().col(1);
  x << "<camera name=\"rgb\" pos=\"" << v3(X_WC.translation()) << "\" xyaxes=\"" << v3(xm) << " "
    << v3(ym) << "\" fovy=\"" << fovy_deg << "\"/>\n";
  x << "<body name=\"plate\" mocap=\"true\"><geom type=\"box\" size=\""
    << 0.5 * config.board.width_m() << " " << 0.5 * config.board.height_m()
    << " 0.002\" material=\"board\" rgba=\"1 1 1 1\"/></body>\n";
  x << "</worldbody></mujoco>\n";
  return x.str();
}

SimHandEyeViews render_hand_eye_views(const SimHandEyeConfig& config) {
  config.validate();
  std::mt19937_64 rng(0xCA11B8A7Eull + config.seed);
  std::normal_distribution<double> N(0.0, 1.0);
  auto gauss3 = [&](double sd) { return Eigen::Vector3d(sd * N(rng), sd * N(rng), sd * N(rng)); };

  SimHandEyeViews out;
  // The trial world's camera, scaled to the image size, moved by the unknown offset.
  sim::CameraParams cam;
  const double scale = static_cast<double>(config.height_px) / cam.height_px;
  cam.width_px = config.width_px;
  cam.height_px = config.height_px;
  cam.px_per_m_at_target *= scale;
  out.K = sim::camera_intrinsics(cam);
  out.X_WC_nominal = sim::camera_pose_X_WC(cam);
  out.X_WC_true = out.X_WC_nominal;
  out.X_WC_true.translation() += gauss3(config.camera_offset_m);
  out.X_WC_true.linear() =
      small_rotation(gauss3(config.camera_offset_rad)) * out.X_WC_nominal.linear();
  // The plate in the arm's frame E: 6 cm out along z_E, turned a little (unknown to the solver).
  out.X_EB_true = Eigen::Isometry3d::Identity();
  out.X_EB_true.translation() = Eigen::Vector3d(0.01, -0.015, 0.06);
  out.X_EB_true.linear() = small_rotation(Eigen::Vector3d(0.1, -0.2, 0.3));

  TempDir dir;
  const std::string png = (dir.path / "board.png").string();
  cv::Mat board = draw_charuco_board(config.board, 100);
  cv::Mat board_bgr;
  cv::cvtColor(board, board_bgr, cv::COLOR_GRAY2BGR);
  // As drawn: on the plate's face toward the camera (+z_P) MuJoCo shows it unmirrored (a mirrored
  // board would find no markers).
  if (!cv::imwrite(png, board_bgr)) throw std::runtime_error("hand-eye sim: cannot write " + png);
  const std::string xml_path = (dir.path / "scene.xml").string();
  {
    std::ofstream f(xml_path);
    f << hand_eye_scene_mjcf(config, out.K, out.X_WC_true, png);
  }
  char err[1000] = "";
  std::unique_ptr<mjModel, void (*)(mjModel*)> m(
      mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err), mj_deleteModel);
  if (!m) throw std::runtime_error(std::string("hand-eye sim: MuJoCo rejected the scene: ") + err);
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
  const sim::EglContext egl("hand-eye sim");
  mjvScene scn;
  mjrContext con;
  mjvOption opt;
  mjvCamera mcam;
  mjv_defaultScene(&scn);
  mjr_defaultContext(&con);
  mjv_defaultOption(&opt);
  mjv_defaultCamera(&mcam);
  mjv_makeScene(m.get(), &scn, 100);
  mjr_makeContext(m.get(), &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  mcam.type = mjCAMERA_FIXED;
  mcam.fixedcamid = mj_name2id(m.get(), mjOBJ_CAMERA, "rgb");
  const mjrRect vp{0, 0, out.K.width, out.K.height};
  cv::RNG pixel_rng(static_cast<std::uint64_t>(0x5EEDull + config.seed));
  for (int i = 0; i < config.poses; ++i) {
    const Eigen::Isometry3d X_WB = out.X_WC_true * sample_plate_in_camera(rng);
    const Eigen::Isometry3d X_WE_true = X_WB * out.X_EB_true.inverse();
    Eigen::Isometry3d X_WE = X_WE_true;
    X_WE.translation() += gauss3(config.arm_pose_noise_m);
    X_WE.linear() = small_rotation(gauss3(config.arm_pose_noise_rad)) * X_WE_true.linear();
    out.X_WE.push_back(X_WE);
    const Eigen::Quaterniond q(X_WB.linear());
    for (int k = 0; k < 3; ++k) d->mocap_pos[k] = X_WB.translation()[k];
    d->mocap_quat[0] = q.w();
    d->mocap_quat[1] = q.x();
    d->mocap_quat[2] = q.y();
    d->mocap_quat[3] = q.z();
    mj_forward(m.get(), d.get());
    mjv_updateScene(m.get(), d.get(), &opt, nullptr, &mcam, mjCAT_ALL, &scn);
    mjr_render(vp, &scn, &con);
    cv::Mat rgb(out.K.height, out.K.width, CV_8UC3);
    mjr_readPixels(rgb.ptr<unsigned char>(), nullptr, vp, &con);
    cv::flip(rgb, rgb, 0);
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (config.image_noise > 0) {
      cv::Mat noise(bgr.size(), CV_32FC3);
      pixel_rng.fill(noise, cv::RNG::NORMAL, 0.0, 255.0 * config.image_noise);
      cv::Mat f;
      bgr.convertTo(f, CV_32FC3);
      f += noise;
      f.convertTo(bgr, CV_8UC3);
    }
    out.images.push_back(bgr);
  }
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  return out;
}

}  // namespace clearbag::calib

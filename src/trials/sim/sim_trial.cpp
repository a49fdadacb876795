// One closed-loop trial in the MuJoCo world, in the `full` or the `pinch` fidelity.
#include "clearbag/trials/sim_trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#ifdef CLEARBAG_HAVE_VIDEOIO
#include <opencv2/videoio.hpp>
#endif
#include <map>
#include <mutex>
#include <random>
#include <ctime>

#include "clearbag/control/kinematic_robot.hpp"
#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/tool_frames.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/contacts.hpp"
#include "clearbag/sim/mujoco_robot.hpp"
#include "clearbag/trials/pinch.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/overlay.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void SimTrialConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("SimTrialConfig." + what); };
  world.validate();
  loop.validate();
  if (pinch_renders < 1 || pinch_renders > 64) bad("pinch_renders: expected 1..64, got " + std::to_string(pinch_renders));
  if (!(pinch_color_noise >= 0) || !std::isfinite(pinch_color_noise)) bad("pinch_color_noise: expected >= 0");
  if (!(pinch_depth_noise_m >= 0) || !std::isfinite(pinch_depth_noise_m)) bad("pinch_depth_noise_m: expected >= 0 m");
  if (!(pinch_depth_dropout >= 0 && pinch_depth_dropout <= 1)) bad("pinch_depth_dropout: expected [0, 1]");
  if (!(pinch_move_s > 0) || !std::isfinite(pinch_move_s)) bad("pinch_move_s: expected > 0 s");
  if (!(full_render_period_s >= 0) || !std::isfinite(full_render_period_s)) bad("full_render_period_s: expected >= 0 s");
  if (!(lifted_height_m > 0) || !std::isfinite(lifted_height_m)) bad("lifted_height_m: expected > 0 m");
  if (reachable_min_cluster < 1) bad("reachable_min_cluster: expected >= 1, got " + std::to_string(reachable_min_cluster));
  if (!(collision.arm_table_force_n >= 0) || !std::isfinite(collision.arm_table_force_n))
    bad("collision.arm_table_force_n: expected a finite value >= 0 N");
  if (!(collision.pad_table_force_n >= 0) || !std::isfinite(collision.pad_table_force_n))
    bad("collision.pad_table_force_n: expected a finite value >= 0 N");
}

namespace {

/// Standard normal quantiles at the midpoints (k + 0.5) / 65536 of 65536 equal-probability bins
/// (|z| <= 4.33): a 16-bit uniform draw indexes it to give a normal draw. Built once per process.
const std::vector<double>& normal_quantiles() {
  static const std::vector<double> table = [] {
    std::vector<double> t(kNoiseTableSize);
    for (int k = 0; k < kNoiseTableSize; ++k) {
      const double p = (k + 0.5) / kNoiseTableSize;
      // Acklam's rational approximation, then one Halley step on erfc (error ~1e-15).
      static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
      static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
      static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
      static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
      double x;
      if (p < 0.02425) {
        const double q = std::sqrt(-2 * std::log(p));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      } else if (p > 1 - 0.02425) {
        const double q = std::sqrt(-2 * std::log(1 - p));
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      } else {
        const double q = p - 0.5, r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
      }
      const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
      const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
      t[k] = x - u / (1 + x * u / 2);
    }
    return t;
  }();
  return table;
}

/// xoshiro256** (Blackman and Vigna): 64 random bits a call, seeded by splitmix64.
struct Xoshiro256 {
  std::uint64_t s[4];
  explicit Xoshiro256(std::uint64_t seed) {
    for (auto& w : s) {
      std::uint64_t z = (seed += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t operator()() {
    const std::uint64_t r = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return r;
  }
};

}  // namespace

void SensorNoiseBuffers::prepare(double color_sigma, double depth_sigma_m) {
  if (color_sigma == color_sigma_ && depth_sigma_m == depth_sigma_m_ && !color_table.empty()) return;
  const std::vector<double>& z = normal_quantiles();
  color_table.resize(kNoiseTableSize);
  depth_table.resize(kNoiseTableSize);
  for (int k = 0; k < kNoiseTableSize; ++k) {
    color_table[k] = static_cast<std::int16_t>(std::lround(std::clamp(color_sigma * z[k], -32767.0, 32767.0)));
    depth_table[k] = static_cast<float>(depth_sigma_m * z[k]);
  }
  color_sigma_ = color_sigma;
  depth_sigma_m_ = depth_sigma_m;
}

RgbdFrame with_sensor_noise(const RgbdFrame& b, const SimTrialConfig& c, cv::RNG& rng, SensorNoiseBuffers& buf) {
  RgbdFrame f = b;
  if (b.color_bgr.type() != CV_8UC3 || (b.has_depth() && b.depth_m.type() != CV_32FC1))
    throw InputError("sensor noise: expected a CV_8UC3 colour image and CV_32FC1 depth");
  buf.prepare(c.pinch_color_noise, c.pinch_depth_noise_m);
  // The frame's own stream: 64 bits from rng seed a fast generator; every colour channel takes 16
  // fresh bits (a normal draw by the quantile table), every depth pixel 32 (noise and dropout).
  std::uint64_t seed = static_cast<std::uint64_t>(rng.next()) << 32;
  seed |= rng.next();
  Xoshiro256 gen(seed);
  const std::int16_t* ctab = buf.color_table.data();
  // Fresh images: `f = b` shares b's pixels, and writing into them (as create() on the shared
  // header would) adds every frame's noise to the base render: a random walk, not fresh noise.
  f.color_bgr = cv::Mat(b.color_bgr.size(), CV_8UC3);
  const int ncol = b.color_bgr.cols * 3;
  for (int v = 0; v < b.color_bgr.rows; ++v) {
    const std::uint8_t* src = b.color_bgr.ptr<std::uint8_t>(v);
    std::uint8_t* dst = f.color_bgr.ptr<std::uint8_t>(v);
    int u = 0;
    for (; u + 4 <= ncol; u += 4) {
      const std::uint64_t r = gen();
      for (int j = 0; j < 4; ++j)
        dst[u + j] = cv::saturate_cast<std::uint8_t>(src[u + j] + ctab[(r >> (16 * j)) & 0xffff]);
    }
    if (u < ncol) {
      const std::uint64_t r = gen();
      for (int j = 0; u < ncol; ++u, ++j)
        dst[u] = cv::saturate_cast<std::uint8_t>(src[u] + ctab[(r >> (16 * j)) & 0xffff]);
    }
  }
  if (b.has_depth()) {
    const float* dtab = buf.depth_table.data();
    // Dropped when the 16-bit uniform draw k (k / 65536 in [0, 1)) is below the dropout share.
    const std::uint32_t drop_below =
        static_cast<std::uint32_t>(std::ceil(c.pinch_depth_dropout * kNoiseTableSize));
    f.depth_m = cv::Mat(b.depth_m.size(), CV_32FC1);
    for (int v = 0; v < b.depth_m.rows; ++v) {
      const float* d = b.depth_m.ptr<float>(v);
      float* out = f.depth_m.ptr<float>(v);
      std::uint64_t r = 0;
      for (int u = 0; u < b.depth_m.cols; ++u) {
        if ((u & 1) == 0) r = gen();
        const std::uint32_t bits = static_cast<std::uint32_t>(r >> (32 * (u & 1)));
        const float z = d[u] + dtab[bits & 0xffff];
        out[u] = (d[u] > 0.f && (bits >> 16) >= drop_below) ? (z > 0.f ? z : 0.f) : 0.f;
      }
    }
  }
  return f;
}

namespace {

std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

std::mutex& prepare_mutex(const std::string& key) {
  static std::mutex guard;
  static std::map<std::string, std::unique_ptr<std::mutex>> locks;
  std::lock_guard<std::mutex> lock(guard);
  auto& m = locks[key];
  if (!m) m = std::make_unique<std::mutex>();
  return *m;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

RgbdFrame to_frame(const sim::RenderedFrame& r, const sim::World& world, double stamp_s) {
  RgbdFrame f;
  f.color_bgr = r.color_bgr;
  f.depth_m = r.depth_sensor_m;
  f.stamp_s = stamp_s;
  f.intrinsics = sim::camera_intrinsics(world.config().camera);
  f.camera_model = world.camera_model();
  return f;
}

/// Pinch fidelity: the settled bag does not move, so a few renders of it stand for the stream;
/// each frame gets fresh sensor noise (colour, depth noise, extra dropout), stamped at the rate.
class SettledSceneCamera final : public Camera {
 public:
  SettledSceneCamera(std::vector<RgbdFrame> base, double rate_hz, const SimTrialConfig& c, std::uint64_t seed)
      : base_(std::move(base)), period_(1.0 / rate_hz), c_(c), rng_(static_cast<std::uint64_t>(seed | 1)) {}
  std::optional<RgbdFrame> next_frame() override {
    const RgbdFrame& b = base_[count_ % base_.size()];
    RgbdFrame f = with_sensor_noise(b, c_, rng_, noise_);
    f.stamp_s = count_ * period_;
    ++count_;
    return f;
  }
  std::string name() const override { return "settled-scene"; }

 private:
  std::vector<RgbdFrame> base_;
  double period_;
  const SimTrialConfig& c_;
  cv::RNG rng_;
  SensorNoiseBuffers noise_;
  std::uint64_t count_ = 0;
};

/// Full fidelity: the world rendered as it is (physics running) every full_render_period_s of sim
/// time, fresh sensor noise on every frame, stamped with sim time.
class RenderingCamera final : public Camera {
 public:
  RenderingCamera(const sim::World& world, sim::Renderer& renderer, const SimTrialConfig& c, std::uint64_t seed,
                  double& render_wall_s)
      : world_(world), renderer_(renderer), c_(c), seed_(seed), rng_(seed * 31 + 7), render_wall_s_(render_wall_s) {}
  std::optional<RgbdFrame> next_frame() override {
    if (world_.status().unstable) return std::nullopt;
    const double t = world_.time_s();
    if (!last_ || t + 1e-9 >= next_render_s_) {
      const auto t0 = Clock::now();
      last_ = to_frame(renderer_.render(seed_ * 1000003 + count_++), world_, t);
      render_wall_s_ += seconds_since(t0);
      next_render_s_ = t + c_.full_render_period_s;
      if (c_.full_render_period_s <= 0) return last_;  // every frame a render of its own
    }
    RgbdFrame f = with_sensor_noise(*last_, c_, rng_, noise_);
    f.stamp_s = t;
    return f;
  }
  std::string name() const override { return "mujoco-rgbd"; }

 private:
  const sim::World& world_;
  sim::Renderer& renderer_;
  const SimTrialConfig& c_;
  std::uint64_t seed_, count_ = 0;
  cv::RNG rng_;
  SensorNoiseBuffers noise_;
  std::optional<RgbdFrame> last_;
  double next_render_s_ = 0.0;
  double& render_wall_s_;
};

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out << j.dump(2) << "\n";
}

cv::Mat overlay_for(GraspPlanner& planner, const PerceptionResult& p) {
  if (!p.last_frame) return {};
  if (auto* classical = dynamic_cast<vision::ClassicalPlannerBase*>(&planner))
    return vision::draw_overlay(p.last_frame->color_bgr, classical->last_detection());
  return vision::draw_proposals_overlay(p.last_frame->color_bgr, p.last_plan, 90.0);
}

cv::Mat tile_strip(const std::vector<cv::Mat>& tiles, int per_row) {
  if (tiles.empty()) return {};
  const int w = tiles[0].cols, h = tiles[0].rows;
  const int rows = (static_cast<int>(tiles.size()) + per_row - 1) / per_row;
  cv::Mat strip(rows * h, std::min<int>(per_row, tiles.size()) * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(strip(cv::Rect((i % per_row) * w, (i / per_row) * h, w, h)));
  return strip;
}

}  // namespace

cv::Mat draw_clusters_plot(const PerceptionResult& p, int size_px) {
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  if (p.window.empty()) {
    cv::putText(img, "no proposals", {20, size_px / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 1, cv::LINE_AA);
    return img;
  }
  // Extent: all points, at least 10 cm wide, square.
  Eigen::Vector2d lo = p.window[0].first.p_WG.head<2>(), hi = lo;
  for (const auto& [g, t] : p.window) lo = lo.cwiseMin(g.p_WG.head<2>()), hi = hi.cwiseMax(g.p_WG.head<2>());
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  const double span = std::max(0.10, 1.2 * (hi - lo).maxCoeff());
  const int margin = 50;
  const double s = (size_px - 2 * margin) / span;
  auto px = [&](const Eigen::Vector3d& q) {
    // x_W to the right, y_W up.
    return cv::Point(static_cast<int>(size_px / 2 + s * (q.x() - mid.x())),
                     static_cast<int>(size_px / 2 - s * (q.y() - mid.y())));
  };
  const cv::Scalar palette[] = {{40, 39, 214}, {180, 119, 31}, {44, 160, 44}, {14, 127, 255}, {189, 103, 148}, {75, 86, 140}};
  std::vector<int> cluster_of(p.window.size(), -1);
  for (std::size_t c = 0; c < p.clusters.size(); ++c)
    for (int m : p.clusters[c].members)
      if (m >= 0 && m < static_cast<int>(cluster_of.size())) cluster_of[m] = static_cast<int>(c);
  for (std::size_t i = 0; i < p.window.size(); ++i) {
    const int c = cluster_of[i];
    const cv::Scalar col = c < 0 ? cv::Scalar(160, 160, 160) : c < 5 ? palette[c] : palette[5];
    cv::circle(img, px(p.window[i].first.p_WG), 3, col, cv::FILLED, cv::LINE_AA);
  }
  // 1 cm scale bar and axes labels.
  cv::line(img, {margin, size_px - 25}, {margin + static_cast<int>(s * 0.01), size_px - 25}, {0, 0, 0}, 2);
  cv::putText(img, "1 cm", {margin, size_px - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "de-noiser window in W (x right, y up): " + std::to_string(p.window.size()) + " proposals, " +
                       std::to_string(p.clusters.size()) + " clusters",
              {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  if (p.decision) {
    const auto& g = p.decision->cluster.pose;
    const cv::Point c = px(g.p_WG);
    const Eigen::Vector3d d(std::cos(g.theta_rad), std::sin(g.theta_rad), 0);
    cv::line(img, px(g.p_WG - 0.02 * d), px(g.p_WG + 0.02 * d), {200, 200, 0}, 2, cv::LINE_AA);
    cv::drawMarker(img, c, {0, 0, 0}, cv::MARKER_CROSS, 18, 2);
    // neighbour radius
    cv::circle(img, c, static_cast<int>(s * 0.01), {0, 0, 0}, 1, cv::LINE_AA);
    char buf[160];
    std::snprintf(buf, sizeof buf, "decision: (%.3f, %.3f) m, theta %.0f deg, %d members (%.0f %%)%s", g.p_WG.x(),
                  g.p_WG.y(), g.theta_rad * 180 / M_PI, p.decision->cluster.size, 100 * p.decision->cluster.share,
                  p.decision->early ? ", early" : "");
    cv::putText(img, buf, {10, 42}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  }
  return img;
}

std::string kinematic_dry_run(const sim::World& world, const GraspPose& grasp, const SimTrialConfig& config) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::KinematicRobotConfig kc;
  kc.object_width_m = 0.006;  // what the pads close on when they catch film (the sim's opening)
  control::KinematicRobot robot(model, world.robot().q_neutral, kc);
  ClosedLoopConfig loop = config.loop;
  // From q_neutral the pre-grasp is a real move (the pinch fidelity's IK placement shortens it).
  loop.executor.move_duration_s = std::max(loop.executor.move_duration_s, control::ExecutorConfig{}.move_duration_s);
  const control::ExecutionResult r = execute(robot, grasp, loop);
  if (r.success) return "";
  return r.abort_reason.empty() ? std::string("not done") : r.abort_reason;
}

SimGraspResult execute_sim_grasp(sim::World& world, const GraspPose& grasp, const SimTrialConfig& config_in,
                                 bool place_at_pregrasp, const CycleObserver& observer) {
  SimTrialConfig config = config_in;
  if (place_at_pregrasp) config.loop.executor.move_duration_s = config.pinch_move_s;
  config.loop.validate();
  SimGraspResult g;
  nlohmann::json& det = g.details;
  det["landed_on"] = sim::to_string(world.classify_point(grasp.p_WG));
  {
    // Ground truth: how far (in the table plane) the grasp point is from the seal (the border ring).
    // Distance to the ring's polyline through its particles.
    const std::vector<int> ring = world.bag_layout().border_ring();
    const Eigen::Vector2d g = grasp.p_WG.head<2>();
    double seal_m = 1e9;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Eigen::Vector2d a = world.film_position_W(ring[k]).head<2>();
      const Eigen::Vector2d b = world.film_position_W(ring[(k + 1) % ring.size()]).head<2>();
      const double len2 = (b - a).squaredNorm();
      const double t = len2 > 0 ? std::clamp((g - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
      seal_m = std::min(seal_m, (a + t * (b - a) - g).norm());
    }
    if (!ring.empty()) det["seal_distance_m"] = seal_m;
  }
  if (place_at_pregrasp) {
    // The arm at the pre-grasp by inverse kinematics, with the yaw the executor would choose.
    const control::ArmModel model(clearbag::sawyer_description());
    const JointVector q0 = world.robot().q_neutral;
    const Eigen::Isometry3d X_WE0 = control::tool_pose(model, q0);
    Eigen::Isometry3d X_pre = Eigen::Isometry3d::Identity();
    const control::ExecutorConfig& ex = config.loop.executor;
    X_pre.linear() =
        ex.turn_before_carrying
            ? control::top_down_rotation_for_carry(grasp.theta_rad, ex.lift_theta_rad, X_WE0.linear(), q0[6],
                                                   model.lower_rad[6], model.upper_rad[6])
            : control::top_down_rotation_within_wrist_range(grasp.theta_rad, X_WE0.linear(), q0[6],
                                                            model.lower_rad[6], model.upper_rad[6]);
    X_pre.translation() = grasp.p_WG + Eigen::Vector3d(0, 0, config.loop.executor.pregrasp_height_m);
    const auto ik0 = Clock::now();
    const auto q_pre = sim::solve_ik(world, X_pre, q0);
    det["ik_wall_s"] = seconds_since(ik0);
    if (!q_pre) {
      g.failure = FailureMode::kJointLimit;
      det["abort_reason"] = "no inverse-kinematics solution for the pre-grasp within the joint limits";
      return g;
    }
    world.set_arm_configuration(*q_pre);
  }
  sim::MujocoRobot robot(world, 0.005);
  std::optional<bool> held_at_lift;
  // Contacts of the arm and the pads with the table, every control cycle (ground truth).
  std::optional<nlohmann::json> collision;
  int max_arm_table_contacts = 0;
  double max_pad_table_force_n = 0.0;
  const sim::RobotContactGeoms contact_geoms = sim::robot_contact_geoms(world.model());  // once, not per cycle
  // Optional profile per executor phase (SimTrialConfig::profile_steps).
  std::map<std::string, std::pair<sim::StepStats, double>> profile;  // phase -> (steps, thread CPU s)
  double last_cpu = thread_cpu_s();
  if (config.profile_steps) world.set_step_profiling(true);
  const auto result = execute(robot, grasp, config.loop, [&](const control::ExecutorCommand& cmd, const JointState& s) {
    if (config.profile_steps) {
      const double cpu = thread_cpu_s();
      auto& slot = profile[control::to_string(cmd.phase)];
      slot.first += world.take_step_stats();
      slot.second += cpu - last_cpu;
      last_cpu = cpu;
    }
    if (!held_at_lift && cmd.phase == control::ExecutorPhase::kLift) held_at_lift = world.capture().captured;
    const sim::RobotContacts c = sim::robot_table_contacts(world.model(), world.data(), contact_geoms);
    max_arm_table_contacts = std::max(max_arm_table_contacts, c.arm_table_contacts);
    max_pad_table_force_n = std::max(max_pad_table_force_n, c.pad_table_force_n);
    if (!collision && sim::is_collision(c, config.collision))
      collision = nlohmann::json{{"t_s", world.time_s()},
                                 {"phase", control::to_string(cmd.phase)},
                                 {"arm_table_contacts", c.arm_table_contacts},
                                 {"arm_table_force_n", c.arm_table_force_n},
                                 {"pad_table_force_n", c.pad_table_force_n}};
    if (observer) observer(cmd, s);
  });
  if (config.profile_steps) {
    world.set_step_profiling(false);
    nlohmann::json p = nlohmann::json::object();
    for (const auto& [phase, v] : profile) {
      const sim::StepStats& st = v.first;
      const double n = std::max<long>(st.steps, 1);
      p[phase] = {{"steps", st.steps},
                  {"sim_s", st.steps * world.timestep_s()},
                  {"cpu_s", v.second},
                  {"step_s", st.step_s},
                  {"world_own_s", st.capture_s},
                  {"mj_position_s", st.timer_s[mjTIMER_POSITION]},
                  {"mj_kinematics_s", st.timer_s[mjTIMER_POS_KINEMATICS]},
                  {"mj_inertia_s", st.timer_s[mjTIMER_POS_INERTIA]},
                  {"mj_collision_s", st.timer_s[mjTIMER_POS_COLLISION]},
                  {"mj_make_s", st.timer_s[mjTIMER_POS_MAKE]},
                  {"mj_project_s", st.timer_s[mjTIMER_POS_PROJECT]},
                  {"mj_velocity_s", st.timer_s[mjTIMER_VELOCITY]},
                  {"mj_actuation_s", st.timer_s[mjTIMER_ACTUATION]},
                  {"mj_acceleration_s", st.timer_s[mjTIMER_ACCELERATION]},
                  {"mj_constraint_s", st.timer_s[mjTIMER_CONSTRAINT]},
                  {"mean_ncon", st.ncon / n},
                  {"mean_nefc", st.nefc / n},
                  {"mean_solver_iter", st.solver_iter / n},
                  {"max_ncon", st.max_ncon},
                  {"max_nefc", st.max_nefc},
                  {"max_solver_iter", st.max_solver_iter}};
    }
    det["step_profile"] = p;
  }
  det["max_arm_table_contacts"] = max_arm_table_contacts;
  det["max_pad_table_force_n"] = max_pad_table_force_n;
  if (collision) det["collision"] = *collision;
  det["execute_sim_s"] = result.duration_s;
  nlohmann::json log = nlohmann::json::array();
  for (const auto& tr : result.transitions)
    log.push_back({{"t_s", tr.t_s}, {"from", control::to_string(tr.from)}, {"to", control::to_string(tr.to)},
                   {"reason", tr.reason}});
  det["transitions"] = log;
  if (!result.abort_reason.empty()) det["abort_reason"] = result.abort_reason;
  det["max_joint_speed_ratio"] = result.max_joint_speed_ratio;
  const int jl = result.status_counts[static_cast<int>(control::ControlStatus::kJointLimit)];
  det["joint_limit_cycles"] = jl;

  // Ground truth.
  const auto& cap = world.capture();
  const sim::GraspOutcome truth = sim::classify_outcome(world, config.lifted_height_m);
  det["ground_truth"] = sim::to_string(truth);
  det["ridge_height_m"] = cap.max_ridge_height_m;
  det["n_caught"] = cap.n_caught;
  det["n_slipped"] = cap.n_slipped;
  const sim::FilmHeightStats film = world.film_heights(config.lifted_height_m);
  det["lifted_fraction"] = film.fraction_above_lift;
  det["film_median_height_m"] = film.median_m;  // as the ROS sim node's TrialOutcome.lift_height_m
  det["ball_between_pads"] = world.ball_between_pads();  // a success may hold the bag by the ball
  det["peak_speed"] = world.status().peak_speed;  // how close the run came to SimConfig::max_speed_m_s
  det["peak_speed_dof"] = world.status().peak_speed_dof;
  TrialEvidence ev;
  ev.unstable = world.status().unstable;
  if (ev.unstable) det["unstable_reason"] = world.status().reason;
  ev.executor_done = result.success;
  ev.abort_phase = aborted_from(result.transitions);
  ev.abort_reason = result.abort_reason;
  ev.joint_limit_cycles = jl;
  ev.collision = collision.has_value();
  ev.film_caught_at_close = cap.decided && cap.n_caught > 0;
  ev.film_held_at_lift = held_at_lift;
  ev.lifted_and_held = truth == sim::GraspOutcome::kSuccess;
  ev.ball_only = truth == sim::GraspOutcome::kBallOnly;
  g.failure = classify_failure(ev);
  g.execution = result;
  return g;
}

TrialOutcome run_sim_trial(const TrialSpec& spec, const SimTrialConfig& config_in, const PlannerFactory& planners,
                           const TrialRecording& rec) {
  const auto wall0 = Clock::now();
  SimTrialConfig config = config_in;
  config.world.bag = sim::parse_bag_state(spec.bag);
  config.world.tips = sim::parse_tip_material(spec.tips);
  config.world.seed = spec.seed;
  if (spec.fidelity != "pinch" && spec.fidelity != "full")
    throw ConfigError("trial: fidelity must be pinch or full, got '" + spec.fidelity + "'");
  const bool pinch = spec.fidelity == "pinch";
  if (pinch) config.loop.executor.move_duration_s = config.pinch_move_s;
  config.validate();

  TrialOutcome o;
  o.spec = spec;
  nlohmann::json& det = o.details;
  const bool recording = !rec.dir.empty();
  if (recording) fs::create_directories(rec.dir);
  const double cpu0 = thread_cpu_s();
  auto finish = [&]() -> TrialOutcome {
    o.success = o.failure == FailureMode::kNone;
    o.wall_time_s = seconds_since(wall0);
    // This thread's CPU time: what the trial cost one core, whatever else ran beside it (the
    // renderer's own threads not included).
    det["cpu_s"] = thread_cpu_s() - cpu0;
    if (recording) write_json((fs::path(rec.dir) / "outcome.json").string(), to_json(o));
    return o;
  };

  // The world and the settled bag.
  auto t = Clock::now();
  double c = thread_cpu_s();
  sim::World world(config.world);
  det["model_wall_s"] = seconds_since(t);
  det["model_cpu_s"] = thread_cpu_s() - c;
  t = Clock::now();
  bool settled = false;
  {
    // One worker settles a seed; others wait and then load it from the cache.
    std::lock_guard<std::mutex> lock(prepare_mutex(spec.bag + "/" + std::to_string(spec.seed)));
    try {
      settled = world.prepare(config.cache_dir);
    } catch (const InputError& e) {  // a damaged cache file: settle afresh, without the cache
      det["cache_error"] = e.what();
      settled = world.prepare("");
    }
  }
  // Fresh and cached states step identically from here (restore resets the solver's warm start).
  if (settled) world.restore_state(world.save_state());
  if (!settled) {
    o.failure = FailureMode::kUnstable;
    det["unstable_reason"] = "while settling the bag: " + world.status().reason;
    return finish();
  }
  det["prepare_wall_s"] = seconds_since(t);
  // Loaded from the cache when the world spent no time settling (World::last_prepare_wall_s).
  det["settled_from_cache"] = !config.cache_dir.empty() && world.last_prepare_wall_s() == 0.0;
  det["ball_inside_bag"] = world.ball_inside_bag();

  // Perception. Renderers are made and destroyed under one lock: every Renderer opens and, when
  // destroyed, terminates the process's one EGL display, which would pull it from under another
  // worker's renderer. Rendering is a small part of a pinch trial, so the lock costs little.
  std::unique_ptr<GraspPlanner> planner = planners(spec.planner);
  double render_wall_s = 0.0;
  sim::MujocoRobot robot(world, 0.005);  // the clock while the camera streams (full)
  PerceptionResult perception;
  std::unique_lock<std::mutex> render_lock(render_mutex());
  std::optional<sim::Renderer> renderer;
  renderer.emplace(world);
  t = Clock::now();
  c = thread_cpu_s();
  if (pinch) {
    std::vector<RgbdFrame> base;
    for (int k = 0; k < config.pinch_renders; ++k) {
      const auto r0 = Clock::now();
      base.push_back(to_frame(renderer->render(spec.seed * 1000003 + k), world, 0.0));
      render_wall_s += seconds_since(r0);
    }
    if (!recording) {
      renderer.reset();
      render_lock.unlock();
    }
    SettledSceneCamera camera(std::move(base), config.loop.frame_rate_hz, config, spec.seed * 7919 + 17);
    perception = perceive(camera, *planner, config.loop);
  } else {
    RenderingCamera camera(world, *renderer, config, spec.seed, render_wall_s);
    perception = perceive(camera, *planner, config.loop, &robot);
    if (!recording) {
      renderer.reset();
      render_lock.unlock();
    }
  }
  det["perceive_wall_s"] = seconds_since(t);
  det["perceive_cpu_s"] = thread_cpu_s() - c;
  det["render_wall_s"] = render_wall_s;
  det["planner_wall_s"] = perception.planner_wall_s;
  det["frames"] = perception.frames;
  det["frames_with_grasp"] = perception.frames_with_grasp;
  det["no_grasp_reasons"] = perception.no_grasp_reasons;
  if (recording && perception.last_frame) {
    cv::imwrite((fs::path(rec.dir) / "frame.png").string(), perception.last_frame->color_bgr);
    const cv::Mat ov = overlay_for(*planner, perception);
    if (!ov.empty()) cv::imwrite((fs::path(rec.dir) / "overlay.png").string(), ov);
    cv::imwrite((fs::path(rec.dir) / "clusters.png").string(), draw_clusters_plot(perception));
  }
  if (world.status().unstable) {
    o.failure = FailureMode::kUnstable;
    det["unstable_reason"] = world.status().reason;
    return finish();
  }
  if (!perception.decision) {
    o.failure = FailureMode::kNoGraspFound;
    return finish();
  }
  const control::DenoiseDecision& decision = *perception.decision;
  GraspPose grasp = decision.cluster.pose;
  if (config.prefer_reachable) {
    // The decision, else the biggest other cluster the arm can carry through (kinematic dry run).
    const auto r0 = Clock::now();
    nlohmann::json tried = nlohmann::json::array();
    std::string why = kinematic_dry_run(world, grasp, config);
    tried.push_back({{"cluster_size", decision.cluster.size}, {"result", why.empty() ? "ok" : why}});
    if (!why.empty()) {
      for (const control::GraspCluster& c : perception.clusters) {
        if (c.size < config.reachable_min_cluster) break;  // biggest first
        if ((c.pose.p_WG - decision.cluster.pose.p_WG).norm() < 1e-9 && c.pose.theta_rad == decision.cluster.pose.theta_rad)
          continue;  // the decision itself
        const std::string w = kinematic_dry_run(world, c.pose, config);
        tried.push_back({{"cluster_size", c.size}, {"p_WG", {c.pose.p_WG.x(), c.pose.p_WG.y(), c.pose.p_WG.z()}},
                         {"theta", c.pose.theta_rad}, {"result", w.empty() ? "ok" : w}});
        if (w.empty()) {
          grasp = c.pose;
          why.clear();
          break;
        }
      }
    }
    det["reachability"] = {{"tried", tried}, {"replaced", tried.size() > 1 && why.empty()},
                           {"wall_s", seconds_since(r0)}};
  }
  o.grasp = grasp;
  o.decide_time_s = perception.decide_time_s;
  o.landed_on = sim::to_string(world.classify_point(grasp.p_WG));
  det["decision"] = {{"early", decision.early},
                     {"cluster_size", decision.cluster.size},
                     {"cluster_share", decision.cluster.share},
                     {"position_spread_m", decision.cluster.position_spread_m},
                     {"theta_spread_rad", decision.cluster.theta_spread_rad},
                     {"window_size", decision.window_size}};

  // Execution.
  std::vector<cv::Mat> tiles;
  double next_tile_s = world.time_s();
  double record_wall_s = 0.0;
  CycleObserver recorder;
  if (recording)
    recorder = [&](const control::ExecutorCommand& cmd, const JointState&) {
      if (world.time_s() + 1e-9 < next_tile_s) return;
      const auto r0 = Clock::now();
      cv::Mat img = renderer->render(spec.seed * 1000003 + 999).color_bgr, tile;
      cv::resize(img, tile, {rec.strip_width_px, rec.strip_width_px * img.rows / img.cols}, 0, 0, cv::INTER_AREA);
      char buf[64];
      std::snprintf(buf, sizeof buf, "t=%.1f s %s", world.time_s(), control::to_string(cmd.phase));
      cv::putText(tile, buf, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
      tiles.push_back(tile);
      next_tile_s += rec.strip_period_s;
      record_wall_s += seconds_since(r0);
    };
  t = Clock::now();
  c = thread_cpu_s();
  const SimGraspResult g = execute_sim_grasp(world, grasp, config, pinch, recorder);
  det.update(g.details);
  det["execute_wall_s"] = seconds_since(t) - record_wall_s;
  det["execute_cpu_s"] = thread_cpu_s() - c;
  o.failure = g.failure;

  if (recording && !tiles.empty()) {
    cv::imwrite((fs::path(rec.dir) / "strip.png").string(), tile_strip(tiles, 6));
#ifdef CLEARBAG_HAVE_VIDEOIO
    cv::VideoWriter video((fs::path(rec.dir) / "grasp.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          4.0, tiles[0].size());
    if (video.isOpened())
      for (const auto& tile : tiles) video.write(tile);
#endif
  }
  return finish();
}

std::unique_ptr<Camera> make_full_fidelity_camera(const sim::World& world, sim::Renderer& renderer,
                                                  const SimTrialConfig& config, std::uint64_t seed,
                                                  double* render_wall_s) {
  config.validate();
  // RenderingCamera keeps references: this owns the config copy and the wall-time counter.
  struct Owning final : Camera {
    Owning(const sim::World& w, sim::Renderer& r, const SimTrialConfig& c, std::uint64_t s, double* out)
        : config(c), out_wall_s(out), camera(w, r, config, s, wall_s) {}
    std::optional<RgbdFrame> next_frame() override {
      const double before = wall_s;
      auto f = camera.next_frame();
      if (out_wall_s) *out_wall_s += wall_s - before;
      return f;
    }
    std::string name() const override { return camera.name(); }
    SimTrialConfig config;
    double wall_s = 0.0;
    double* out_wall_s;
    RenderingCamera camera;
  };
  return std::make_unique<Owning>(world, renderer, config, seed, render_wall_s);
}

TrialFunction make_sim_trial_function(const SimTrialConfig& config, PlannerFactory planners) {
  config.validate();
  return [config, planners = std::move(planners)](const TrialSpec& spec) {
    return run_sim_trial(spec, config, planners);
  };
}

}  // namespace clearbag::trials

// Benchmark rows of the trials module: the per-frame sensor noise of a pinch trial and the
// kinematic dry run that checks a grasp's reachability.
#include <memory>
#include <opencv2/core.hpp>

#include "bench_rows.hpp"
#include "clearbag/sim/sensor_noise.hpp"
#include "clearbag/trials/sim_trial.hpp"

namespace clearbag::bench {
namespace {

// Sensor noise on one 1280x720 RGB-D frame like the sim camera's (the cost depends on size only).
std::function<void()> sensor_noise() {
  struct State {
    trials::SimTrialConfig config;
    RgbdFrame base;
    cv::RNG rng{2};
    sim::SensorNoiseBuffers buffers;
  };
  auto s = std::make_shared<State>();
  s->base.color_bgr.create(720, 1280, CV_8UC3);
  s->base.depth_m.create(720, 1280, CV_32FC1);
  cv::RNG init(1);
  init.fill(s->base.color_bgr, cv::RNG::UNIFORM, 0, 256);
  init.fill(s->base.depth_m, cv::RNG::UNIFORM, 0.5, 1.2);
  return [s] { sim::with_sensor_noise(s->base, s->config.sensor_noise, s->rng, s->buffers); };
}

// The executor's whole sequence on the kinematic robot for one grasp (no physics).
std::function<void()> dry_run() {
  struct State {
    trials::SimTrialConfig config;
    sim::World world{sim::SimConfig{}};
    GraspPose g;
  };
  auto s = std::make_shared<State>();
  s->g.p_WG = Eigen::Vector3d(0.6, 0.0, -0.015);
  s->g.theta_rad = 0.3;
  return [s] { trials::kinematic_dry_run(s->world, s->g, s->config); };
}

}  // namespace

std::vector<Workload> trials_workloads() {
  return {{"trials_sensor_noise", 1, sensor_noise}, {"trials_dry_run", 1, dry_run}};
}

std::vector<BenchRow> trials_rows(const BenchOptions& opt) {
  const auto w = trials_workloads();
  return {{"trials: sensor noise on a 1280x720 RGB-D frame (every pinch frame)",
           "trials_sensor_noise_ms",
           1000 * seconds_per_op(w[0], opt.repetitions > 0 ? opt.repetitions : 30), "ms", ""},
          {"trials: kinematic dry run of the executor (reachability check)", "trials_dry_run_ms",
           1000 * seconds_per_op(w[1], opt.repetitions > 0 ? opt.repetitions : 3), "ms", ""}};
}

}  // namespace clearbag::bench

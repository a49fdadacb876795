// clearbag bench rows of the trials module: the per-frame sensor noise of a pinch trial and the
// kinematic dry run that checks a grasp's reachability.
#include <opencv2/core.hpp>

#include "bench_registry.hpp"
#include "clearbag/sim/sensor_noise.hpp"
#include "clearbag/trials/sim_trial.hpp"

namespace clearbag::cli {
namespace {

std::vector<BenchRow> trials_rows(const BenchOptions& opt) {
  std::vector<BenchRow> rows;
  trials::SimTrialConfig config;
  RgbdFrame base;  // a 1280x720 frame like the sim camera's (the noise cost depends on size only)
  base.color_bgr.create(720, 1280, CV_8UC3);
  base.depth_m.create(720, 1280, CV_32FC1);
  cv::RNG init(1);
  init.fill(base.color_bgr, cv::RNG::UNIFORM, 0, 256);
  init.fill(base.depth_m, cv::RNG::UNIFORM, 0.5, 1.2);
  cv::RNG rng(2);
  sim::SensorNoiseBuffers buffers;
  const int reps = opt.repetitions > 0 ? opt.repetitions : 30;
  const double t = median_seconds(reps, [&] { sim::with_sensor_noise(base, config.sensor_noise, rng, buffers); });
  rows.push_back({"trials: sensor noise on a 1280x720 RGB-D frame (every pinch frame)", "trials_sensor_noise_ms",
                  1000 * t, "ms", ""});
  sim::SimConfig cfg;
  const sim::World world(cfg);
  GraspPose g;
  g.p_WG = Eigen::Vector3d(0.6, 0.0, -0.015);
  g.theta_rad = 0.3;
  const double d = median_seconds(opt.repetitions > 0 ? opt.repetitions : 3,
                                  [&] { trials::kinematic_dry_run(world, g, config); });
  rows.push_back({"trials: kinematic dry run of the executor (reachability check)", "trials_dry_run_ms", 1000 * d,
                  "ms", ""});
  return rows;
}

const bool registered = register_bench("trials", trials_rows);

}  // namespace
}  // namespace clearbag::cli

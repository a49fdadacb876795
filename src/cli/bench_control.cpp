// clearbag bench rows of the control module: one PD control step and one de-noiser update.
#include <random>

#include "bench_registry.hpp"
#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"

namespace clearbag::cli {
namespace {

// One PdController::update = FK + Jacobian + damped pseudo-inverse + PD + safety checks.
double control_step_us(int repetitions) {
  const control::ArmModel model(clearbag::sawyer_description());
  control::PdController pd(model);
  const control::PoseTrajectory traj(
      control::tool_pose(model, model.q_neutral),
      [&] {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() << 0.545, 0.086, -0.015;
        X.linear() = R_WG_from_yaw(1.0);
        return X;
      }(),
      0.0, 10.0);
  constexpr int kBatch = 200;
  std::vector<JointVector> qs(kBatch);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.05);
  for (auto& q : qs) {
    q = model.q_neutral;
    for (int i = 0; i < kArmDof; ++i) q[i] += n(rng);
  }
  double sink = 0.0;
  int k = 0;
  const double s = median_seconds(repetitions, [&] {
    for (int b = 0; b < kBatch; ++b, ++k) {
      const double t = 0.005 * (k % 2000);
      sink += pd.update(qs[b], t, traj.sample(t)).qdot_rad_s[0];
    }
  });
  volatile double keep = sink;
  (void)keep;
  return s / kBatch * 1e6;
}

// One Denoiser::add with 300 proposals in the window (the count limit evicts one per add).
double denoise_us(int repetitions) {
  control::DenoiserConfig cfg;
  cfg.max_count = 300;
  cfg.window_s = 1e9;
  cfg.early_decision = false;
  control::Denoiser d(cfg);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  std::uniform_real_distribution<double> th(0.0, 3.14159);
  constexpr int kPool = 1000, kBatch = 100;
  std::vector<GraspPose> pool(kPool);
  for (int i = 0; i < kPool; ++i) {
    // three clusters and some scatter, like a planner flickering between grasps
    const double cx[3] = {0.55, 0.60, 0.50}, cy[3] = {0.08, 0.02, 0.12};
    const int c = i % 4;
    pool[i].p_WG =
        c < 3 ? Eigen::Vector3d(cx[c] + n(rng), cy[c] + n(rng), -0.015)
              : Eigen::Vector3d(0.45 + 0.2 * th(rng) / 3.14, 0.2 * th(rng) / 3.14 - 0.05, -0.015);
    pool[i].theta_rad = th(rng);
  }
  double t = 0.0;
  int k = 0;
  for (int i = 0; i < 300; ++i) d.add(pool[k++ % kPool], t += 0.05);
  double sink = 0.0;
  const double s = median_seconds(repetitions, [&] {
    for (int b = 0; b < kBatch; ++b) sink += d.add(pool[k++ % kPool], t += 0.05).best->size;
  });
  volatile double keep = sink;
  (void)keep;
  return s / kBatch * 1e6;
}

const bool registered = register_bench("control", [](const BenchOptions& o) {
  const int reps = o.repetitions > 0 ? o.repetitions : 200;
  std::vector<BenchRow> rows;
  rows.push_back({"control step (FK + Jacobian + DLS pseudo-inverse + PD)", "control_step_us",
                  control_step_us(reps), "us", "<= 10 us"});
  rows.push_back({"de-noiser update, 300 proposals in the window", "denoise_us", denoise_us(reps),
                  "us", "<= 50 us"});
  return rows;
});

}  // namespace
}  // namespace clearbag::cli

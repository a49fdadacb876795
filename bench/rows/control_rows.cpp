// Benchmark rows of the control module: one PD control step and one de-noiser update.
#include <memory>
#include <random>

#include "bench_rows.hpp"
#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/so3.hpp"
#include "clearbag/control/tool_frames.hpp"

namespace clearbag::bench {
namespace {

// One PdController::update = FK + Jacobian + damped pseudo-inverse + PD + safety checks; a call
// runs kBatch of them on perturbed joint states along a 10 s trajectory.
std::function<void()> control_step() {
  struct State {
    control::ArmModel model{clearbag::sawyer_description()};
    control::PdController pd{model};
    control::PoseTrajectory traj{control::tool_pose(model, model.q_neutral),
                                 [] {
                                   Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
                                   X.translation() << 0.545, 0.086, -0.015;
                                   X.linear() = R_WG_from_yaw(1.0);
                                   return X;
                                 }(),
                                 0.0, 10.0};
    std::vector<JointVector> qs;
    int k = 0;
    double sink = 0.0;
  };
  auto s = std::make_shared<State>();
  s->qs.resize(200);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.05);
  for (auto& q : s->qs) {
    q = s->model.q_neutral;
    for (int i = 0; i < kArmDof; ++i) q[i] += n(rng);
  }
  return [s] {
    for (std::size_t b = 0; b < s->qs.size(); ++b, ++s->k) {
      const double t = 0.005 * (s->k % 2000);
      s->sink += s->pd.update(s->qs[b], t, s->traj.sample(t)).qdot_rad_s[0];
    }
    volatile double keep = s->sink;
    (void)keep;
  };
}

// One Denoiser::add with 300 proposals in the window (the count limit evicts one per add); a call
// runs 100 of them.
std::function<void()> denoise() {
  struct State {
    control::Denoiser d{[] {
      control::DenoiserConfig cfg;
      cfg.max_count = 300;
      cfg.window_s = 1e9;
      cfg.early_decision = false;
      return cfg;
    }()};
    std::vector<GraspPose> pool;
    double t = 0.0, sink = 0.0;
    int k = 0;
  };
  auto s = std::make_shared<State>();
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  std::uniform_real_distribution<double> th(0.0, 3.14159);
  constexpr int kPool = 1000;
  s->pool.resize(kPool);
  for (int i = 0; i < kPool; ++i) {
    // three clusters and some scatter, like a planner flickering between grasps
    const double cx[3] = {0.55, 0.60, 0.50}, cy[3] = {0.08, 0.02, 0.12};
    const int c = i % 4;
    s->pool[i].p_WG =
        c < 3 ? Eigen::Vector3d(cx[c] + n(rng), cy[c] + n(rng), -0.015)
              : Eigen::Vector3d(0.45 + 0.2 * th(rng) / 3.14, 0.2 * th(rng) / 3.14 - 0.05, -0.015);
    s->pool[i].theta_rad = th(rng);
  }
  for (int i = 0; i < 300; ++i) s->d.add(s->pool[s->k++ % kPool], s->t += 0.05);
  return [s] {
    for (int b = 0; b < 100; ++b)
      s->sink += s->d.add(s->pool[s->k++ % kPool], s->t += 0.05).best->size;
    volatile double keep = s->sink;
    (void)keep;
  };
}

}  // namespace

std::vector<Workload> control_workloads() {
  return {{"control_step", 200, control_step}, {"denoise", 100, denoise}};
}

std::vector<BenchRow> control_rows(const BenchOptions& o) {
  const int reps = o.repetitions > 0 ? o.repetitions : 200;
  const auto w = control_workloads();
  return {{"control step (FK + Jacobian + DLS pseudo-inverse + PD)", "control_step_us",
           1e6 * seconds_per_op(w[0], reps), "us", "<= 10 us"},
          {"de-noiser update, 300 proposals in the window", "denoise_us",
           1e6 * seconds_per_op(w[1], reps), "us", "<= 50 us"}};
}

}  // namespace clearbag::bench

// Google Benchmark programs of the control module (build with -DCLEARBAG_BUILD_BENCHMARKS=ON).
#include <benchmark/benchmark.h>

#include <random>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/so3.hpp"
#include "register_workloads.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
class ArmFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override {
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0.0, 0.05);
    qs.resize(256);
    for (auto& q : qs) {
      q = model.q_neutral;
      for (int i = 0; i < kArmDof; ++i) q[i] += n(rng);
    }
    desired.p_WE << 0.545, 0.086, 0.0;
    desired.R_WE = R_WG_from_yaw(1.0);
    desired.v_WE << 0.01, 0.0, -0.01;
    desired.w_WE << 0.0, 0.0, 0.05;
  }
  const ArmModel model{sawyer_description()};
  std::vector<JointVector> qs;
  PoseSample desired;
};
}  // namespace

BENCHMARK_F(ArmFixture, BM_Control_ForwardKinematics)(benchmark::State& st) {
  KinematicsWorkspace ws(model);
  size_t k = 0;
  for (auto _ : st) {
    forward_kinematics(model, qs[k++ & 255], ws);
    benchmark::DoNotOptimize(ws.X_WE);
  }
}

BENCHMARK_F(ArmFixture, BM_Control_Jacobian)(benchmark::State& st) {
  KinematicsWorkspace ws(model);
  Jacobian67 J;
  size_t k = 0;
  for (auto _ : st) {
    forward_kinematics(model, qs[k++ & 255], ws);
    jacobian_WE(model, ws, J);
    benchmark::DoNotOptimize(J);
  }
}

BENCHMARK_F(ArmFixture, BM_Control_DampedPseudoInverse)(benchmark::State& st) {
  KinematicsWorkspace ws(model);
  Jacobian67 J;
  forward_kinematics(model, model.q_neutral, ws);
  jacobian_WE(model, ws, J);
  Vector6d V;
  V << 0.1, -0.2, 0.05, 0.3, 0.0, -0.1;
  JointVector qdot;
  double s = 0.0;
  for (auto _ : st) {
    damped_pseudo_inverse_solve(J, V, 0.04, 0.04, qdot, s);
    benchmark::DoNotOptimize(qdot);
  }
}

BENCHMARK_F(ArmFixture, BM_Control_Step)(benchmark::State& st) {
  PdController pd(model);
  size_t k = 0;
  double t = 0.0;
  for (auto _ : st) {
    const ControlOutput out = pd.update(qs[k++ & 255], t += 0.005, desired);
    benchmark::DoNotOptimize(out.qdot_rad_s);
  }
}

static void BM_Control_So3ExpLog(benchmark::State& st) {
  Eigen::Vector3d w(0.3, -1.2, 0.8);
  for (auto _ : st) {
    w = so3_log(so3_exp(w));
    benchmark::DoNotOptimize(w);
  }
}
BENCHMARK(BM_Control_So3ExpLog);

static void BM_Control_DenoiseUpdate(benchmark::State& st) {
  DenoiserConfig cfg;
  cfg.max_count = static_cast<int>(st.range(0));
  cfg.window_s = 1e9;
  cfg.early_decision = false;
  Denoiser d(cfg);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<GraspPose> pool(1024);
  for (auto& g : pool) {
    g.p_WG << 0.55 + n(rng), 0.08 + n(rng), -0.015;
    g.theta_rad = std::abs(n(rng)) * 100.0;
  }
  double t = 0.0;
  size_t k = 0;
  for (int i = 0; i < cfg.max_count; ++i) d.add(pool[k++ & 1023], t += 0.05);
  for (auto _ : st) {
    auto u = d.add(pool[k++ & 1023], t += 0.05);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_Control_DenoiseUpdate)->Arg(100)->Arg(300)->Arg(1000);

// The workloads of `clearbag bench`'s control rows, as BM_<key> (bench/rows/control_rows.cpp).
namespace {
const bool registered_workloads =
    clearbag::bench::register_workloads(clearbag::bench::control_workloads());
}  // namespace

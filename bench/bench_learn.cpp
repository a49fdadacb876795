// Google Benchmark: learned planners' inference on one 64x36 frame, one LibTorch thread.
#include <benchmark/benchmark.h>

#include <random>

#include "clearbag/learn/model.hpp"
#include "register_workloads.hpp"

namespace {

using namespace clearbag::learn;

class LearnInference : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override {
    set_num_threads(1);
    frame.color_bgr = cv::Mat(kNetHeight, kNetWidth, CV_8UC3);
    cv::randu(frame.color_bgr, 0, 255);
    frame.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
    for (int v = 0; v < kNetHeight; v += 3)
      for (int u = 0; u < kNetWidth; u += 2) frame.depth_m.at<float>(v, u) = 0.6f;
  }
  NetFrame frame;
};

BENCHMARK_DEFINE_F(LearnInference, BM_Learn_PaperNet)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kPaper;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_PaperNet)->Unit(benchmark::kMillisecond);

BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapNet)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.angle_source =
      AngleSource::kNet;                // the default (edge) is BM_Learn_HeatmapNetEdgeAngle
  info.config.test_time_flips = false;  // one pass (flips, the default: ..Flips, ..FlipsCoverage)
  info.config.rank = PeakRanking::kHitMass;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapNet)->Unit(benchmark::kMillisecond);

BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapNetEdgeAngle)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.angle_source = AngleSource::kEdge;
  info.config.test_time_flips = false;
  info.config.rank = PeakRanking::kHitMass;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapNetEdgeAngle)->Unit(benchmark::kMillisecond);

BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapNetFlips)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.test_time_flips = true;
  info.config.rank = PeakRanking::kHitMass;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapNetFlips)->Unit(benchmark::kMillisecond);

// Test-time flips with the coverage ranking and the edge angle: the decoding cross-validation
// found best for the top three.
BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapNetFlipsCoverage)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.test_time_flips = true;
  info.config.rank = PeakRanking::kCoverage;
  info.config.angle_source = AngleSource::kEdge;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapNetFlipsCoverage)
    ->Unit(benchmark::kMillisecond);

// The default decoding with the hedged best grasp computed on every frame (the worst case of
// LearnConfig::hedge_temperature / hedge_confidence: the tempered map's geometric median).
BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapNetFlipsCoverageHedged)
(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.test_time_flips = true;
  info.config.rank = PeakRanking::kCoverage;
  info.config.angle_source = AngleSource::kEdge;
  info.config.hedge_temperature = 2;
  info.config.hedge_confidence = 2;
  GraspModel model(info);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapNetFlipsCoverageHedged)
    ->Unit(benchmark::kMillisecond);

// The coverage ranking (PeakRanking::kCoverage) with the edge angle, for one net (arg 1) and for
// ensembles of 2 and 3 nets (one forward pass each, maps averaged).
BENCHMARK_DEFINE_F(LearnInference, BM_Learn_HeatmapCoverageEnsemble)(benchmark::State& state) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.rank = PeakRanking::kCoverage;
  info.config.test_time_flips = false;  // one pass per net
  GraspModel model(info);
  for (int k = 1; k < state.range(0); ++k) {
    ModelInfo more = info;
    more.config.seed = info.config.seed + unsigned(k);
    model.add_member(GraspModel(more));
  }
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(frame));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_HeatmapCoverageEnsemble)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_DEFINE_F(LearnInference, BM_Learn_Preprocess)(benchmark::State& state) {
  NormStats stats;
  for (auto _ : state) benchmark::DoNotOptimize(make_input_chw(frame, stats));
}
BENCHMARK_REGISTER_F(LearnInference, BM_Learn_Preprocess)->Unit(benchmark::kMicrosecond);

}  // namespace

// The workloads of `clearbag bench`'s learn rows, as BM_<key> (bench/rows/learn_rows.cpp).
namespace {
const bool registered_workloads =
    clearbag::bench::register_workloads(clearbag::bench::learn_workloads());
}  // namespace

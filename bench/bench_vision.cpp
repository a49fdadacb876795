// Google Benchmark: the classical planners on the synthetic 1280x720 frame, one OpenCV thread.
//   cmake -S . -B build -DCLEARBAG_BUILD_BENCHMARKS=ON && cmake --build build --target bench_vision
//   build/bench/bench_vision
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"

namespace {
using namespace clearbag;

class VisionFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State& state) override {
    cv::setNumThreads(1);
    const double factor = static_cast<double>(state.range(0)) / 1280.0;
    frame = vision::draw_synthetic_frame(vision::SyntheticScene{}.scaled(factor));
    frame.camera_model = std::make_shared<ScaleShiftCameraModel>(
        vision::paper_camera_for_image(frame.width(), frame.height(), vision::PaperFrameKind::kFull));
  }
  RgbdFrame frame;
};

template <typename Planner>
void run(benchmark::State& state, const RgbdFrame& frame) {
  Planner planner;
  for (auto _ : state) {
    PlanResult r = planner.plan(frame);
    benchmark::DoNotOptimize(r);
  }
  state.counters["found"] = planner.plan(frame).found();
}

BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Classical)(benchmark::State& state) {
  run<vision::ClassicalPlanner>(state, frame);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_ClassicalExact)(benchmark::State& state) {
  run<vision::ClassicalExactPlanner>(state, frame);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_ClassicalDepth)(benchmark::State& state) {
  run<vision::DepthAwareClassicalPlanner>(state, frame);
}
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Classical)->Arg(1280)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_ClassicalExact)->Arg(1280)->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_ClassicalDepth)->Arg(1280)->Unit(benchmark::kMillisecond);

void BM_Vision_PrincipalAxis(benchmark::State& state) {
  std::vector<cv::Point> pts;
  for (int i = 0; i < state.range(0); ++i) pts.emplace_back(i, i / 2);
  for (auto _ : state) benchmark::DoNotOptimize(vision::principal_axis_angle(pts));
}
BENCHMARK(BM_Vision_PrincipalAxis)->Arg(500);
}  // namespace

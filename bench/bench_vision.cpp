// Google Benchmark: the classical planners on the synthetic 1280x720 frame, one OpenCV thread.
//   cmake -S . -B build -DCLEARBAG_BUILD_BENCHMARKS=ON && cmake --build build --target bench_vision
//   build/bench/bench_vision
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "register_workloads.hpp"

namespace {
using namespace clearbag;

class VisionFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State& state) override {
    cv::setNumThreads(1);
    const double factor = static_cast<double>(state.range(0)) / 1280.0;
    frame = vision::draw_synthetic_frame(vision::SyntheticScene{}.scaled(factor));
    frame.camera_model = std::make_shared<ScaleShiftCameraModel>(vision::paper_camera_for_image(
        frame.width(), frame.height(), vision::PaperFrameKind::kFull));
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
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Classical)
    ->Arg(1280)
    ->Arg(640)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_ClassicalExact)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_ClassicalDepth)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);

// The steps, one at a time, at 1280x720: where the planners' time goes.
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_GaussianColour)(benchmark::State& state) {
  cv::Mat out;
  for (auto _ : state) cv::GaussianBlur(frame.color_bgr, out, cv::Size(7, 7), 0);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_Grey)(benchmark::State& state) {
  cv::Mat out;
  for (auto _ : state) cv::cvtColor(frame.color_bgr, out, cv::COLOR_BGR2GRAY);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_Canny)(benchmark::State& state) {
  cv::Mat grey, out;
  cv::cvtColor(frame.color_bgr, grey, cv::COLOR_BGR2GRAY);
  for (auto _ : state) cv::Canny(grey, out, 100, 200);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_Median15)(benchmark::State& state) {
  cv::Mat out;
  for (auto _ : state) cv::medianBlur(frame.color_bgr, out, 15);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_ReduceBy4)(benchmark::State& state) {
  cv::Mat out;
  const cv::Size size(frame.width() / 4, frame.height() / 4);
  for (auto _ : state) cv::resize(frame.color_bgr, out, size, 0, 0, cv::INTER_AREA);
}
BENCHMARK_DEFINE_F(VisionFixture, BM_Vision_Step_ValidateFrame)(benchmark::State& state) {
  for (auto _ : state) validate_frame(frame, "bench");
}
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_GaussianColour)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_Grey)->Arg(1280)->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_Canny)->Arg(1280)->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_Median15)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_ReduceBy4)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_REGISTER_F(VisionFixture, BM_Vision_Step_ValidateFrame)
    ->Arg(1280)
    ->Unit(benchmark::kMillisecond);

void BM_Vision_PrincipalAxis(benchmark::State& state) {
  std::vector<cv::Point> pts;
  for (int i = 0; i < state.range(0); ++i) pts.emplace_back(i, i / 2);
  for (auto _ : state) benchmark::DoNotOptimize(vision::principal_axis_angle(pts));
}
BENCHMARK(BM_Vision_PrincipalAxis)->Arg(500);
}  // namespace

// The workloads of `clearbag bench`'s vision rows, as BM_<key> (bench/rows/vision_rows.cpp).
namespace {
const bool registered_workloads =
    clearbag::bench::register_workloads(clearbag::bench::vision_workloads());
}  // namespace

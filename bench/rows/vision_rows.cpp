// Benchmark rows of the vision module: the classical planners on a 1280x720 frame (the synthetic
// frame the repo draws) or on the frames given with --frames. One OpenCV thread.
#include <algorithm>
#include <ctime>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

#include "bench_rows.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/io/image_io.hpp"
#include "clearbag/io/npy.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/paper_camera.hpp"
#include "clearbag/vision/synthetic.hpp"

namespace clearbag::bench {

namespace {
namespace fs = std::filesystem;

// Frames for the planner timings: --frames as an (N, H, W, 3) uint8 npy or a folder of PNGs.
std::vector<RgbdFrame> load_bench_frames(const std::string& path) {
  std::vector<RgbdFrame> frames;
  if (path.empty()) {
    frames.push_back(vision::draw_synthetic_frame(vision::SyntheticScene{}));
  } else if (fs::is_directory(path)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.path().extension() == ".png" || e.path().extension() == ".PNG")
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path + ": no .png files in this folder");
    for (const auto& f : files) {
      RgbdFrame fr;
      fr.color_bgr = read_color_image(f.string());
      frames.push_back(fr);
    }
  } else {
    const npy::Array a = npy::read_checked(path, npy::DType::kUint8, {0, 0, 0, 3});
    const std::size_t n = a.shape[0], h = a.shape[1], w = a.shape[2];
    if (n == 0 || h == 0 || w == 0)
      throw InputError(path + ": no frames in " + npy::shape_string(a.shape));
    for (std::size_t i = 0; i < n; ++i) {
      RgbdFrame fr;
      fr.color_bgr = cv::Mat(int(h), int(w), CV_8UC3,
                             const_cast<std::uint8_t*>(a.data<std::uint8_t>()) + i * h * w * 3)
                         .clone();
      frames.push_back(fr);
    }
  }
  for (auto& f : frames)
    f.camera_model = std::make_shared<ScaleShiftCameraModel>(
        vision::paper_camera_for_image(f.width(), f.height()));
  return frames;
}

// Median wall time [ms] and median CPU time of this thread [ms] per plan() call. With one OpenCV
// thread the CPU time is what the call costs an idle core, however loaded the machine is.
struct PlannerTimes {
  double wall_ms = 0.0, cpu_ms = 0.0;
};

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One plan() call per call, cycling through the frames.
template <typename Planner>
std::function<std::function<void()>()> plan_setup(const std::string& frames_path) {
  return [frames_path] {
    cv::setNumThreads(1);
    auto frames = std::make_shared<const std::vector<RgbdFrame>>(load_bench_frames(frames_path));
    auto planner = std::make_shared<Planner>();
    auto i = std::make_shared<std::size_t>(0);
    return std::function<void()>(
        [frames, planner, i] { planner->plan((*frames)[(*i)++ % frames->size()]); });
  };
}

PlannerTimes planner_times(const Workload& w, int repeats) {
  const std::function<void()> call = w.setup();
  std::vector<double> cpu;
  cpu.reserve(repeats + 1);
  PlannerTimes t;
  t.wall_ms = 1e3 * median_seconds(repeats, [&] {
                const double c0 = thread_cpu_s();
                call();
                cpu.push_back(thread_cpu_s() - c0);
              });
  cpu.erase(cpu.begin());  // the warm-up call
  std::nth_element(cpu.begin(), cpu.begin() + cpu.size() / 2, cpu.end());
  t.cpu_ms = 1e3 * cpu[cpu.size() / 2];
  return t;
}
}  // namespace

std::vector<Workload> vision_workloads(const std::string& frames_path) {
  return {{"classical", 1, plan_setup<vision::ClassicalPlanner>(frames_path)},
          {"classical_exact", 1, plan_setup<vision::ClassicalExactPlanner>(frames_path)},
          {"classical_depth", 1, plan_setup<vision::DepthAwareClassicalPlanner>(frames_path)}};
}

std::vector<BenchRow> vision_rows(const BenchOptions& o) {
  const std::vector<RgbdFrame> frames = load_bench_frames(o.frames_path);
  const int prev_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const std::string where = o.frames_path.empty() ? std::string("synthetic 1280x720 frame")
                                                  : std::to_string(frames.size()) + " frames " +
                                                        std::to_string(frames[0].width()) + "x" +
                                                        std::to_string(frames[0].height());
  vision::ClassicalPlanner fast;
  vision::ClassicalExactPlanner exact;
  // Agreement: same best contour (centroid within 1 px of the image, or both no grasp).
  int same = 0;
  for (const auto& f : frames) {
    const PlanResult a = fast.plan(f), b = exact.plan(f);
    if (a.found() == b.found() && (!a.found() || (a.best().uv_px - b.best().uv_px).norm() <= 1.0))
      ++same;
  }
  const int n_fast = o.repetitions > 0 ? o.repetitions : 101;
  const int n_exact = o.repetitions > 0 ? o.repetitions : 15;
  const auto w = vision_workloads(o.frames_path);
  const PlannerTimes t_fast = planner_times(w[0], n_fast);
  const PlannerTimes t_exact = planner_times(w[1], n_exact);
  const PlannerTimes t_depth = planner_times(w[2], n_fast);
  cv::setNumThreads(prev_threads);
  return {
      {"classical planner (" + where + ")", "classical_ms", t_fast.wall_ms, "ms",
       "<= 5 ms at 1280x720"},
      {"classical-exact planner (" + where + ")", "classical_exact_ms", t_exact.wall_ms, "ms",
       "~95 ms (paper code)"},
      {"classical-depth planner (" + where + ")", "classical_depth_ms", t_depth.wall_ms, "ms", ""},
      {"classical-exact / classical time ratio", "classical_speedup",
       t_exact.wall_ms / t_fast.wall_ms, "x", ""},
      {"classical planner, CPU time of its thread", "classical_cpu_ms", t_fast.cpu_ms, "ms",
       "<= 5 ms at 1280x720"},
      {"classical-exact planner, CPU time of its thread", "classical_exact_cpu_ms", t_exact.cpu_ms,
       "ms", ""},
      {"classical picks the same target as exact", "classical_agreement_pct",
       100.0 * same / frames.size(), "%", "100 %"},
  };
}

}  // namespace clearbag::bench

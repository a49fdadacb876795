// clearbag bench rows of the learn module: inference per 64x36 frame on one thread.
#include <random>

#include "bench_registry.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/learn/model.hpp"

namespace clearbag::cli {
namespace {

learn::NetFrame random_frame(unsigned seed) {
  std::mt19937 rng(seed);
  learn::NetFrame f;
  f.color_bgr = cv::Mat(learn::kNetHeight, learn::kNetWidth, CV_8UC3);
  f.depth_m = cv::Mat(learn::kNetHeight, learn::kNetWidth, CV_32FC1, cv::Scalar(0.f));
  cv::randu(f.color_bgr, 0, 255);
  std::uniform_real_distribution<float> d(0.5f, 0.7f);
  for (int v = 0; v < f.depth_m.rows; v += 3)
    for (int u = 0; u < f.depth_m.cols; u += 2) f.depth_m.at<float>(v, u) = d(rng);
  return f;
}

std::vector<BenchRow> learn_rows(const BenchOptions& opts) {
  learn::set_num_threads(1);
  const int reps = opts.repetitions > 0 ? opts.repetitions : 200;
  const auto frame = random_frame(7);
  std::vector<BenchRow> rows;
  // Inference time does not depend on the weights' values: untrained nets of each architecture.
  for (auto arch : {learn::Architecture::kPaper, learn::Architecture::kHeatmap}) {
    learn::ModelInfo info;
    info.architecture = arch;
    // The net's own angle head: the edge-tangent angle (the default) has its own row below.
    info.config.angle_source = learn::AngleSource::kNet;
    info.config.test_time_flips = false;  // one pass; the default decoding has its own row
    info.config.rank = learn::PeakRanking::kHitMass;
    learn::GraspModel model(info);
    const double s = median_seconds(reps, [&] { (void)model.predict(frame); });
    const bool paper = arch == learn::Architecture::kPaper;
    rows.push_back({paper ? "learn: paper net, one 64x36 frame (preprocess+forward)"
                          : "learn: heatmap net, one 64x36 frame (+ peaks, net angle)",
                    paper ? "paper_net_ms" : "heatmap_ms", 1e3 * s, "ms",
                    paper ? "<= 0.5 ms" : "<= 2 ms"});
  }
  // Heatmap decode options: the grasp angle from the colour-edge tangent, test-time flips (the
  // frame and its three flips as one batch of four), and flips with the coverage ranking.
  for (int variant = 0; variant < 3; ++variant) {
    learn::ModelInfo info;
    info.architecture = learn::Architecture::kHeatmap;
    info.config.angle_source = learn::AngleSource::kEdge;
    info.config.test_time_flips = variant >= 1;
    info.config.rank = variant == 2 ? learn::PeakRanking::kCoverage : learn::PeakRanking::kHitMass;
    learn::GraspModel model(info);
    const double s = median_seconds(reps, [&] { (void)model.predict(frame); });
    const char* names[] = {"learn: heatmap net, angle from the edge tangent",
                           "learn: heatmap net, test-time flips (batch of 4), edge angle",
                           "learn: heatmap net, flips + coverage ranking, edge angle (default)"};
    const char* keys[] = {"heatmap_edge_ms", "heatmap_flips_ms", "heatmap_flips_coverage_ms"};
    rows.push_back({names[variant], keys[variant], 1e3 * s, "ms", "<= 2 ms"});
  }
  // The hedged best grasp in its most expensive form: flips + coverage + edge angle
  // with the tempered map's geometric median computed on every frame (confidence > 1: always).
  {
    learn::ModelInfo info;
    info.architecture = learn::Architecture::kHeatmap;
    info.config.hedge_temperature = 2;
    info.config.hedge_confidence = 2;
    learn::GraspModel model(info);
    const double s = median_seconds(reps, [&] { (void)model.predict(frame); });
    rows.push_back({"learn: heatmap net, default + hedged best (median every frame, T 2)",
                    "heatmap_flips_coverage_hedge_ms", 1e3 * s, "ms", "<= 2 ms"});
  }
  // The default decoding with the coverage ranking, and ensembles of 2 and 3 nets (one forward
  // pass each, maps averaged) with the edge angle.
  for (int nets : {1, 2, 3}) {
    learn::ModelInfo info;
    info.architecture = learn::Architecture::kHeatmap;
    info.config.rank = learn::PeakRanking::kCoverage;
    info.config.test_time_flips = false;  // one pass per net
    learn::GraspModel model(info);
    for (int k = 1; k < nets; ++k) {
      learn::ModelInfo more = info;
      more.config.seed = info.config.seed + unsigned(k);
      model.add_member(learn::GraspModel(more));
    }
    const double s = median_seconds(reps, [&] { (void)model.predict(frame); });
    const std::string n = std::to_string(nets);
    rows.push_back({nets == 1 ? "learn: heatmap net, coverage ranking, edge angle"
                              : "learn: ensemble of " + n + " heatmap nets, coverage, edge angle",
                    nets == 1 ? "heatmap_coverage_ms" : "heatmap_ensemble" + n + "_ms", 1e3 * s,
                    "ms", "<= 2 ms"});
  }
  return rows;
}

const bool registered = register_bench("learn", learn_rows);

}  // namespace
}  // namespace clearbag::cli

// Benchmark rows of the learn module: inference per 64x36 frame on one thread. Inference time does
// not depend on the weights' values, so the nets are untrained nets of each architecture.
#include <memory>
#include <random>

#include "bench_rows.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/learn/model.hpp"

namespace clearbag::bench {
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

// One predict() on a random 64x36 frame of a model built from `info` (plus `extra_nets` ensemble
// members with the next seeds).
std::function<std::function<void()>()> predict_setup(learn::ModelInfo info, int extra_nets = 0) {
  return [info, extra_nets] {
    learn::set_num_threads(1);
    auto model = std::make_shared<learn::GraspModel>(info);
    for (int k = 1; k <= extra_nets; ++k) {
      learn::ModelInfo more = info;
      more.config.seed = info.config.seed + unsigned(k);
      model->add_member(learn::GraspModel(more));
    }
    auto frame = std::make_shared<const learn::NetFrame>(random_frame(7));
    return std::function<void()>([model, frame] { (void)model->predict(*frame); });
  };
}

learn::ModelInfo heatmap(learn::AngleSource angle, bool flips, learn::PeakRanking rank) {
  learn::ModelInfo info;
  info.architecture = learn::Architecture::kHeatmap;
  info.config.angle_source = angle;
  info.config.test_time_flips = flips;
  info.config.rank = rank;
  return info;
}

struct LearnRow {
  std::string name, key, target;
  Workload workload;
};

std::vector<LearnRow> learn_table() {
  using learn::AngleSource;
  using learn::PeakRanking;
  learn::ModelInfo paper = heatmap(AngleSource::kNet, false, PeakRanking::kHitMass);
  paper.architecture = learn::Architecture::kPaper;
  // The hedged best grasp in its most expensive form: flips + coverage + edge angle with the
  // tempered map's geometric median computed on every frame (confidence > 1: always).
  learn::ModelInfo hedged;
  hedged.architecture = learn::Architecture::kHeatmap;
  hedged.config.hedge_temperature = 2;
  hedged.config.hedge_confidence = 2;
  const auto coverage =
      heatmap(AngleSource::kEdge, false, PeakRanking::kCoverage);  // one pass per net
  std::vector<LearnRow> t = {
      {"learn: paper net, one 64x36 frame (preprocess+forward)",
       "paper_net_ms",
       "<= 0.5 ms",
       {"paper_net", 1, predict_setup(paper)}},
      {"learn: heatmap net, one 64x36 frame (+ peaks, net angle)",
       "heatmap_ms",
       "<= 2 ms",
       {"heatmap", 1, predict_setup(heatmap(AngleSource::kNet, false, PeakRanking::kHitMass))}},
      {"learn: heatmap net, angle from the edge tangent",
       "heatmap_edge_ms",
       "<= 2 ms",
       {"heatmap_edge", 1,
        predict_setup(heatmap(AngleSource::kEdge, false, PeakRanking::kHitMass))}},
      {"learn: heatmap net, test-time flips (batch of 4), edge angle",
       "heatmap_flips_ms",
       "<= 2 ms",
       {"heatmap_flips", 1,
        predict_setup(heatmap(AngleSource::kEdge, true, PeakRanking::kHitMass))}},
      {"learn: heatmap net, flips + coverage ranking, edge angle (default)",
       "heatmap_flips_coverage_ms",
       "<= 2 ms",
       {"heatmap_flips_coverage", 1,
        predict_setup(heatmap(AngleSource::kEdge, true, PeakRanking::kCoverage))}},
      {"learn: heatmap net, default + hedged best (median every frame, T 2)",
       "heatmap_flips_coverage_hedge_ms",
       "<= 2 ms",
       {"heatmap_flips_coverage_hedge", 1, predict_setup(hedged)}},
      {"learn: heatmap net, coverage ranking, edge angle",
       "heatmap_coverage_ms",
       "<= 2 ms",
       {"heatmap_coverage", 1, predict_setup(coverage)}},
  };
  for (int nets : {2, 3}) {
    const std::string n = std::to_string(nets);
    t.push_back({"learn: ensemble of " + n + " heatmap nets, coverage, edge angle",
                 "heatmap_ensemble" + n + "_ms",
                 "<= 2 ms",
                 {"heatmap_ensemble" + n, 1, predict_setup(coverage, nets - 1)}});
  }
  return t;
}

}  // namespace

std::vector<Workload> learn_workloads() {
  std::vector<Workload> w;
  for (auto& r : learn_table()) w.push_back(r.workload);
  return w;
}

std::vector<BenchRow> learn_rows(const BenchOptions& opts) {
  const int reps = opts.repetitions > 0 ? opts.repetitions : 200;
  std::vector<BenchRow> rows;
  for (const auto& r : learn_table())
    rows.push_back({r.name, r.key, 1e3 * seconds_per_op(r.workload, reps), "ms", r.target});
  return rows;
}

}  // namespace clearbag::bench

#include "clearbag/learn/config.hpp"

#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::learn {

std::string architecture_name(Architecture a) {
  switch (a) {
    case Architecture::kPaper:
      return "paper";
    case Architecture::kHeatmap:
      return "heatmap";
  }
  return "unknown";
}

std::vector<std::string> architecture_names() { return {"heatmap", "paper"}; }

Architecture parse_architecture(const std::string& name) {
  if (name == "paper") return Architecture::kPaper;
  if (name == "heatmap") return Architecture::kHeatmap;
  throw InputError("unknown model architecture '" + name + "': expected heatmap or paper");
}

std::string ranking_name(PeakRanking r) {
  switch (r) {
    case PeakRanking::kPeak:
      return "peak";
    case PeakRanking::kHitMass:
      return "hit_mass";
    case PeakRanking::kExpectedDistance:
      return "expected_distance";
    case PeakRanking::kMedian:
      return "median";
    case PeakRanking::kCoverage:
      return "coverage";
  }
  return "unknown";
}

PeakRanking parse_ranking(const std::string& name) {
  if (name == "peak") return PeakRanking::kPeak;
  if (name == "hit_mass") return PeakRanking::kHitMass;
  if (name == "expected_distance") return PeakRanking::kExpectedDistance;
  if (name == "median") return PeakRanking::kMedian;
  if (name == "coverage") return PeakRanking::kCoverage;
  throw InputError("unknown peak ranking '" + name +
                   "': expected peak, hit_mass, expected_distance, median or coverage");
}

std::string angle_source_name(AngleSource a) { return a == AngleSource::kEdge ? "edge" : "net"; }

AngleSource parse_angle_source(const std::string& name) {
  if (name == "net") return AngleSource::kNet;
  if (name == "edge") return AngleSource::kEdge;
  throw InputError("unknown angle source '" + name + "': expected net or edge");
}

int LearnConfig::effective_epochs() const {
  if (epochs > 0) return epochs;
  return architecture == Architecture::kPaper ? 50 : 20;
}

double LearnConfig::effective_learning_rate() const {
  return learning_rate > 0 ? learning_rate : 1e-3;
}

void LearnConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& what) {
    throw ConfigError("LearnConfig." + field + " " + what);
  };
  if (epochs < 0 || epochs > 10000)
    bad("epochs", "must be in [0, 10000] (0 = default), got " + std::to_string(epochs));
  if (batch_size < 1 || batch_size > 4096)
    bad("batch_size", "must be in [1, 4096], got " + std::to_string(batch_size));
  if (!(learning_rate >= 0 && learning_rate < 1))
    bad("learning_rate", "must be in [0, 1) (0 = default), got " + std::to_string(learning_rate));
  if (!(weight_decay >= 0 && weight_decay < 1))
    bad("weight_decay", "must be in [0, 1), got " + std::to_string(weight_decay));
  if (threads < 1 || threads > 256)
    bad("threads", "must be in [1, 256], got " + std::to_string(threads));
  if (max_shift_px < 0 || max_shift_px > 16)
    bad("max_shift_px", "must be in [0, 16], got " + std::to_string(max_shift_px));
  if (!(heatmap_sigma_px > 0.2 && heatmap_sigma_px < 20))
    bad("heatmap_sigma_px", "must be in (0.2, 20) px, got " + std::to_string(heatmap_sigma_px));
  if (top_k < 1 || top_k > 100) bad("top_k", "must be in [1, 100], got " + std::to_string(top_k));
  if (!(snap_to_edge_px >= 0 && snap_to_edge_px <= 8))
    bad("snap_to_edge_px", "must be in [0, 8] px, got " + std::to_string(snap_to_edge_px));
  if (!(hedge_temperature >= 0 && hedge_temperature <= 100))
    bad("hedge_temperature",
        "must be in [0, 100] (0 = off), got " + std::to_string(hedge_temperature));
  if (!(hedge_confidence >= 0 && hedge_confidence <= 2))
    bad("hedge_confidence", "must be in [0, 2], got " + std::to_string(hedge_confidence));
  if (!(hedge_shrink >= 0 && hedge_shrink <= 1))
    bad("hedge_shrink", "must be in [0, 1], got " + std::to_string(hedge_shrink));
  if (!(peak_min_distance_px >= 0 && peak_min_distance_px < 64))
    bad("peak_min_distance_px",
        "must be in [0, 64) px, got " + std::to_string(peak_min_distance_px));
}

}  // namespace clearbag::learn

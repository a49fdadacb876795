#pragma once
/// The learn module's one configuration struct: network choice, training and inference settings.

#include <string>
#include <vector>

namespace clearbag::learn {

/// Network architectures a model file can hold.
enum class Architecture {
  kPaper,    ///< GraspNetSmall of the paper (section II-C-2): one (x, y, theta) regression
  kHeatmap,  ///< clearbag's fully convolutional net: per-pixel grasp quality and (cos 2θ, sin 2θ)
};

/// How the heatmap net orders the peaks of its grasp-probability map.
enum class PeakRanking {
  kPeak,              ///< by the probability at the peak
  kHitMass,           ///< by the probability mass within 4 px (the hit radius) of the peak
  kExpectedDistance,  ///< by the expected distance [px] from the peak to the grasp, under the map
  kMedian,    ///< first the map's geometric median (the point of least expected distance [px],
              ///< anywhere, not only at a peak), then the peaks by hit mass
  kCoverage,  ///< greedy set cover of the map: each proposal is the pixel whose 4 px disc (the
              ///< hit radius) holds the most probability not yet within the discs of the
              ///< proposals before it (maximises the chance that one of the top k hits)
};
/// Where the heatmap net's proposals take their grasp angle from.
enum class AngleSource {
  kNet,   ///< the net's (cos 2θ, sin 2θ) output, weighted over the peak's 3x3 window
  kEdge,  ///< the tangent of the strongest colour edge at the proposal (film against the green
          ///< mat: edge_tangent_rad); the net's angle where the frame has no edge there
};
/// "net" / "edge"; parse throws InputError on other text.
std::string angle_source_name(AngleSource a);
AngleSource parse_angle_source(const std::string& name);

/// The default order of the heatmap net's proposals (LearnConfig::rank): coverage (with test-time
/// flips, the best decoding on leave-one-session-out cross-validation within the 2 ms budget,
/// docs/design/learned_decoding.md).
inline constexpr PeakRanking kDefaultRanking = PeakRanking::kCoverage;

/// "peak", "hit_mass", "expected_distance", "median", "coverage"; parse throws InputError on other
/// text.
std::string ranking_name(PeakRanking r);
PeakRanking parse_ranking(const std::string& name);

/// "paper" or "heatmap".
std::string architecture_name(Architecture a);
/// Parses "paper" / "heatmap"; throws InputError listing the known names otherwise.
Architecture parse_architecture(const std::string& name);
/// All names, for `clearbag train --help`.
std::vector<std::string> architecture_names();

/// Settings for training and inference. Every field has a default; validate() names a bad one.
struct LearnConfig {
  Architecture architecture = Architecture::kHeatmap;  ///< which network to train
  int epochs = 0;              ///< passes over the training frames; 0 = the architecture's default
                               ///< (paper: 50, as in the paper; heatmap: 20, the cross-validation
                               ///< best, docs/learn.md)
  int batch_size = 16;         ///< frames per optimiser step
  double learning_rate = 0;    ///< Adam step size; 0 = the architecture's default (1e-3 for both)
  double weight_decay = 1e-4;  ///< Adam L2 weight decay
  unsigned seed = 1;           ///< seeds LibTorch's generator, shuffling and augmentations
  int threads = 1;             ///< LibTorch intra-op threads (1 = deterministic for a seed)
  bool augment = true;         ///< shifts, colour jitter, depth dropout (and flips, below)
  bool augment_flips = true;   ///< also mirror and half-turn frames (labels mapped); off keeps any
                               ///< left/right or up/down preference the labellers had
  int max_shift_px = 3;        ///< largest augmentation shift at 64x36 [px]
  bool coord_channels =
      false;  ///< heatmap net: add u, v coordinate input channels (a position prior; off by
              ///< default: cross-validation by session did better without)
  double heatmap_sigma_px =
      3.0;        ///< standard deviation of the Gaussian label heatmap [px at 64x36] (3: the
                  ///< configuration of the cross-validation runs, docs/learn.md)
  int top_k = 5;  ///< how many ranked proposals the heatmap net returns per frame
  double peak_min_distance_px = 3.0;   ///< two heatmap peaks closer than this are one grasp [px]
  PeakRanking rank = kDefaultRanking;  ///< order of the heatmap net's proposals
  AngleSource angle_source =
      AngleSource::kEdge;       ///< heatmap net: where proposals' angles come from (an inference
                                ///< setting: model files without it take this default)
  double snap_to_edge_px = 0;   ///< heatmap net: move each proposal to the strongest colour edge
                                ///< within this radius (snap_to_edge) [px at 64x36]; 0 = off
  bool test_time_flips = true;  ///< heatmap net: average the maps of the frame, its mirror images
                                ///< and its half turn, mapped back (one batch of four; model
                                ///< files without the key take this default)

  /// Heatmap net, hedged best grasp (off by default): when the first proposal's score
  /// (the map's probability within the 4 px hit radius of it) is below hedge_confidence, the
  /// proposal list starts with the geometric median of the tempered map p^(1 / T) (T =
  /// hedge_temperature) instead: the point of least expected distance to the grasp under that
  /// belief, which lowers the mean position error when the map is diffuse and rarely hits. The
  /// other proposals keep their order after it. 0 = off.
  double hedge_temperature = 0;
  double hedge_confidence = 0;  ///< hedge below this first-proposal score (> 1: always) [0, 2]
  /// Moves a hedged point this fraction of the way toward the training label mean recorded in
  /// the model file (a shrinkage toward the prior; 0 = none, 1 = the mean itself) [0, 1].
  double hedge_shrink = 0;
  /// Epochs / learning rate after the architecture defaults are applied.
  int effective_epochs() const;
  double effective_learning_rate() const;
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

}  // namespace clearbag::learn

#pragma once
/// Evaluation of learned models and of any GraspPlanner against labelled frames, with the
/// baselines beside them, plus the contact sheet; and cross-validation by session.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/learn/metrics.hpp"
#include "clearbag/learn/model.hpp"
#include "clearbag/learn/trainer.hpp"

namespace clearbag::learn {

/// Ranked predictions per frame, pixels at 64x36.
using Predictions = std::vector<std::vector<GraspProposal>>;

/// The model's predictions on every frame of the set.
Predictions predict_set(GraspModel& model, const LabelledSet& set);
/// The constant prediction `mean` for every frame ("predict the training mean").
Predictions predict_constant(const GraspLabel& mean, std::size_t n);
/// A planner's predictions on the 64x36 frames of the set (its proposals are in those pixels).
/// Frames where it finds nothing get an empty list.
Predictions predict_planner(GraspPlanner& planner, const LabelledSet& set);

/// Draws a grid of frames (each enlarged `scale` times): the label in green, the best prediction
/// in red and the next two in orange, as line segments through the point at the angle.
void write_contact_sheet(const std::string& path, const LabelledSet& set, const Predictions& pred,
                         int columns = 10, int scale = 4, std::size_t max_frames = 100);

/// Factory for a baseline planner (e.g. the classical one); may return nullptr when unavailable.
using PlannerFactory = std::function<std::unique_ptr<GraspPlanner>()>;

/// A way of decoding the heatmap net's output (no retraining): peak suppression radius, angle
/// source, test-time flips. Cross-validation scores each on every fold's validation session and
/// test fold.
struct DecodeVariant {
  std::string name;                 ///< e.g. "nms6_edge_flips", "s5_nms3_net" with several sigmas
  double heatmap_sigma_px = 1.5;    ///< label sigma the net was trained with [px at 64x36]
  double peak_min_distance_px = 3;  ///< LearnConfig::peak_min_distance_px [px at 64x36]
  double snap_to_edge_px = 0;       ///< LearnConfig::snap_to_edge_px [px at 64x36]
  AngleSource angle_source = AngleSource::kNet;
  bool test_time_flips = false;
  PeakRanking rank = PeakRanking::kHitMass;  ///< kHitMass (peaks) or kCoverage (no peak radius)
  int ensemble = 1;  ///< nets averaged (seeds seed, seed + 1, ...; GraspModel::add_member)
  double hedge_temperature = 0;  ///< LearnConfig::hedge_temperature (0 = no hedged best grasp)
  double hedge_confidence = 0;   ///< LearnConfig::hedge_confidence
  double hedge_shrink = 0;       ///< LearnConfig::hedge_shrink
  /// Starts with a hedged best grasp (the tempered map's geometric median on diffuse maps).
  bool hedged() const { return hedge_temperature > 0; }
  /// `base` with this variant's decoding fields.
  LearnConfig apply(LearnConfig base) const;
  /// Within the planner's 2 ms budget on one core: one net, with or without test-time flips
  /// (the flips' batch of four takes about 1.9 times one pass; an ensemble of
  /// two takes two passes). See DeployBudget for the other sets cross-validation picks among.
  bool deployable() const { return ensemble == 1; }
};

/// A set of decodings within one inference budget, for a nested pick among them only.
struct DeployBudget {
  std::string name;   ///< "deployable", "one_pass", "two_nets"
  int max_nets = 1;   ///< largest ensemble allowed
  bool flips = true;  ///< test-time flips allowed (with one net only)
  bool admits(const DecodeVariant& d) const {
    return d.ensemble <= max_nets && (!d.test_time_flips || (flips && d.ensemble == 1));
  }
};
/// The budgets cross-validation reports a nested pick for: "deployable" (one net, flips allowed:
/// DecodeVariant::deployable), "one_pass" (one net, no flips) and
/// "two_nets" (up to two nets; flips with one net only).
std::vector<DeployBudget> deploy_budgets();
/// The variants cross-validation compares, for each label sigma (one net each): suppression radius
/// 3 (the trained default), 6 and 10 px with peaks ranked by hit mass, and the coverage ranking
/// (PeakRanking::kCoverage, named "cov_..."), each with the net or the edge angle, with and
/// without test-time flips; the first of each sigma is nms3_net.
/// With several `snap_radii_px` (0 = no snapping), each sigma's variants repeat per radius, the
/// unsnapped first; names get "_snapR" for R > 0.
/// With `ensemble` > 1, every variant repeats for the ensemble of that many nets (names prefixed
/// "eN_"), after the single net's.
/// With `hedges`, each sigma's single net also gets hedge_variants() after all of the above.
std::vector<DecodeVariant> decode_variants(const std::vector<double>& sigmas_px,
                                           const std::vector<double>& snap_radii_px = {0.0},
                                           int ensemble = 1, bool hedges = false);
/// The hedged decodings of one net for a sigma: the coverage ranking with the edge
/// angle, with and without test-time flips, whose best grasp becomes the geometric median of the
/// map tempered by T = 0.5, 1, 2, 4 when the first proposal's score is below c = 0.1, 0.2, 0.3,
/// 0.4 or always (c = 2). Names "<base>_hT<T>_c<c>" ("..._cAll" for always). Then, hedging
/// always at T = 1 and 2, the hedged point shrunk 25 % and 50 % toward the training label mean
/// (LearnConfig::hedge_shrink; names "..._cAll_shrink0.25").
std::vector<DecodeVariant> hedge_variants(double sigma_px, bool sigma_in_name);
/// Hedge temperatures and confidences hedge_variants() tries.
std::vector<double> hedge_temperatures();
std::vector<double> hedge_confidences();

/// What cross-validation searches on the validation sessions beyond the decode variants.
struct CrossValidationSearch {
  std::vector<double> heatmap_sigmas_px;  ///< one heatmap net per sigma; empty = base's only
  std::vector<double> snap_radii_px;      ///< snap_to_edge radii to try; empty = {0} (none)
  int ensemble = 1;     ///< > 1: also train that many heatmap nets per sigma (seeds seed, seed + 1,
                        ///< ...) and score their ensemble's decodings too
  bool hedges = false;  ///< also score hedge_variants() (one net); a nested pick by the
                        ///< validation mean position error is reported among the deployable
                        ///< variants (CrossValidationResult::heatmap_selected_mean_px)
};
/// Shortest decimal text of a length, for names ("5", "2.5").
std::string format_px(double v);
/// Validation score used to pick a variant: hit rate + top-3 hit rate.
double selection_score(const Metrics& m);

/// One fold's and the pooled results of cross-validation.
struct CrossValidationResult {
  struct Fold {
    std::vector<int> test_sessions, val_sessions, train_sessions;
    Metrics paper, heatmap, heatmap_expected_distance, heatmap_median, mean, classical;
    bool has_classical = false;
    /// Per decode variant (same order as `variants`): the heatmap net on the validation session
    /// and on the test fold (hit-mass ranking).
    std::vector<Metrics> variant_val, variant_test;
    int selected =
        0;  ///< the first variant with the best selection_score on the validation session
    int selected_deployable = 0;  ///< the same among deployable() variants only
    /// Per budget (same order as `budgets`): the first variant it admits with the best score.
    std::vector<int> selected_budget;
    /// The deployable variant (hedged ones included) with the least mean position error on the
    /// validation session (the first such).
    int selected_mean_px = 0;
  };
  std::vector<DeployBudget> budgets;  ///< deploy_budgets()
  /// Nested selection per budget (the first is heatmap_selected_deployable).
  std::vector<Metrics> heatmap_selected_budget;
  std::vector<DecodeVariant> variants;
  /// Pooled per variant (choosing among these by their test figures would be tuning on test).
  std::vector<Metrics> variant_pooled;
  /// Nested selection: each fold decoded with the variant its validation session picked.
  Metrics heatmap_selected;
  /// The same among the deployable variants (one net, with or without flips: within 2 ms).
  Metrics heatmap_selected_deployable;
  /// Each fold decoded with its selected_mean_px variant (nested, aimed at the mean error).
  Metrics heatmap_selected_mean_px;
  std::vector<Fold> folds;
  /// Pooled over all held-out frames (each frame predicted by the fold that did not train on it).
  /// heatmap uses base.rank; heatmap_expected_distance is the same nets ranked by expected
  /// distance, heatmap_median with the map's geometric median first (PeakRanking::kMedian).
  Metrics paper, heatmap, heatmap_expected_distance, heatmap_median, mean, classical;
  bool has_classical = false;
};

/// Cross-validation by session: the sessions are split into `k` folds of consecutive sessions; for
/// each fold both networks are trained on the others minus one validation session (the session
/// after the fold, cyclically), and tested on the fold. `base` supplies epochs, seed and so on
/// (architecture is overridden). `log` receives progress lines. With search.heatmap_sigmas_px
/// (empty: base's sigma only), one heatmap net per sigma is trained in every fold and the
/// validation session picks the sigma together with the decoding (nested: the test fold is never
/// used to choose); the plain heatmap rows use the first sigma.
CrossValidationResult cross_validate(const std::vector<Session>& sessions, int k,
                                     const LearnConfig& base, const PlannerFactory& classical,
                                     const std::function<void(const std::string&)>& log = {},
                                     const CrossValidationSearch& search = {});

}  // namespace clearbag::learn

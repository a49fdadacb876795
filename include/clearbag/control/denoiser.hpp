#pragma once
/// De-noising grasp proposals by clustering (paper II-D-1).
///
/// Proposals (a grasp pose in W and a stamp) enter a sliding window: the last window_s seconds and
/// at most max_count proposals. Two proposals are neighbours when their grasp points are within
/// neighbour_radius_m of each other (in W). The proposal with the most neighbours wins; its cluster
/// is the winner and its neighbours; the result is the cluster's centroid (the original code's
/// to-do) with the most frequent theta among the members. Theta is periodic modulo pi (170 and 10
/// degrees are 20 degrees apart): it is binned on the half circle, the modal bin wins, and the
/// result is the doubled-angle mean of the members in the modal bin and its two neighbouring bins.
///
/// Decision: the paper waits for the whole window (10 s). Here the decision also comes early, as
/// soon as the biggest cluster holds early_share of the window and at least early_min_count
/// proposals. The decision reports the time it took (from the first proposal).
///
/// Cost: neighbour counts are kept incrementally, so one add() is O(N) distance checks (N the
/// window size) plus O(N + bins) for the result; no allocation after construction.

#include <optional>
#include <vector>

#include "clearbag/core/grasp.hpp"

namespace clearbag::control {

/// Settings of the de-noiser. validate() names the bad field.
struct DenoiserConfig {
  double window_s = 10.0;               ///< sliding time window [s] (paper: 10 s)
  int max_count = 300;                  ///< most proposals kept (the original took 250 at 20 Hz)
  double neighbour_radius_m = 0.01;     ///< neighbour distance in W [m] (paper code: 1 cm)
  double theta_bin_rad = 0.0872664626;  ///< theta bin width [rad] (5 deg; rounded to divide pi)
  bool early_decision = true;  ///< decide before the window is full when one cluster dominates
  double early_share = 0.6;    ///< share of the window the biggest cluster must hold, (0, 1]
  int early_min_count = 20;    ///< and the least number of proposals in it
  void validate() const;
};

/// One cluster: the grasp it stands for and how tight it is.
struct GraspCluster {
  GraspPose pose;                  ///< centroid of the members' p_WG, modal theta in [0, pi)
  int size = 0;                    ///< members (the centre proposal and its neighbours)
  double share = 0.0;              ///< size / proposals in the window
  double position_spread_m = 0.0;  ///< RMS distance of the members from the centroid [m]
  double theta_spread_rad = 0.0;   ///< RMS undirected angle of the members from pose.theta [rad]
  std::vector<int> members;        ///< indices into Denoiser::window() (filled by clusters() only)
};

/// Why a proposal was not taken.
enum class DenoiseReject { kNone, kNonFinite, kNoPose, kOutOfOrder };

/// Result of one add().
struct DenoiseUpdate {
  DenoiseReject rejected = DenoiseReject::kNone;
  std::optional<GraspCluster> best;  ///< the biggest cluster now (members left empty)
  bool decided = false;      ///< a decision stands (early or window full); latched until reset()
  bool decided_now = false;  ///< this add() made the decision
};

/// A decision.
struct DenoiseDecision {
  GraspCluster cluster;          ///< the winning cluster at the time of decision
  bool early = false;            ///< decided before the window was full
  double decision_time_s = 0.0;  ///< stamp of the deciding proposal minus stamp of the first [s]
  int window_size = 0;           ///< proposals in the window then
};

/// The sliding-window clusterer.
class Denoiser {
 public:
  /// Validates config (throws ConfigError).
  explicit Denoiser(const DenoiserConfig& config = {});
  /// Empties the window and clears the decision.
  void reset();
  /// Adds one proposal with a pose in W at stamp_s [s]. Stamps must not decrease. Never throws.
  DenoiseUpdate add(const GraspPose& pose, double stamp_s) noexcept;
  /// Adds a planner proposal (needs its pose mapped into W; uses its stamp_s).
  DenoiseUpdate add(const GraspProposal& proposal) noexcept;
  /// The biggest cluster of the current window, or nothing when empty.
  std::optional<GraspCluster> best() const;
  /// The decision, once made.
  const std::optional<DenoiseDecision>& decision() const { return decision_; }
  /// Forces a decision from the current window (e.g. when the caller's own time-out expires).
  std::optional<DenoiseDecision> decide_now(double stamp_s);
  /// Partition of the window into clusters, biggest first (greedy: the proposal with most
  /// not-yet-assigned neighbours takes them). For plots; O(N^2), allocates.
  std::vector<GraspCluster> clusters() const;
  /// Proposals in the window, oldest first (pose, stamp).
  std::vector<std::pair<GraspPose, double>> window() const;
  /// Proposals in the window now.
  int size() const { return count_; }
  /// Proposals refused since reset() (non-finite, out of order, no pose).
  int rejected_count() const { return rejected_; }
  const DenoiserConfig& config() const { return config_; }

 private:
  int slot(int i) const { return (head_ + i) % cap_; }
  void evict_oldest();
  GraspCluster cluster_of(int centre_slot, std::vector<int>* members) const;
  /// Centroid, modal theta and spreads of the window proposals i (slot j) with in(i, j).
  template <class In>
  GraspCluster summarise(In in, std::vector<int>* members) const;
  int winner_slot() const;

  DenoiserConfig config_;
  int cap_ = 0, head_ = 0, count_ = 0, rejected_ = 0;
  int bins_ = 1;
  double r2_ = 0.0;
  std::vector<Eigen::Vector3d> p_;
  std::vector<double> theta_, stamp_;
  std::vector<int> neighbours_;
  mutable std::vector<double> bin_count_, bin_c_, bin_s_;
  double first_stamp_ = 0.0, last_stamp_ = 0.0;
  bool any_ = false;
  std::optional<DenoiseDecision> decision_;
};

}  // namespace clearbag::control

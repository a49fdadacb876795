#include "clearbag/control/denoiser.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::control {

namespace {
void require(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    std::ostringstream m;
    m << "DenoiserConfig." << field << ": expected " << expected << ", got " << got;
    throw ConfigError(m.str());
  }
}
}  // namespace

void DenoiserConfig::validate() const {
  require(std::isfinite(window_s) && window_s > 0.0, "window_s", "> 0 s", window_s);
  require(max_count >= 1 && max_count <= 100000, "max_count", "1..100000", max_count);
  require(std::isfinite(neighbour_radius_m) && neighbour_radius_m > 0.0, "neighbour_radius_m",
          "> 0 m", neighbour_radius_m);
  require(std::isfinite(theta_bin_rad) && theta_bin_rad >= 0.001 && theta_bin_rad <= kPi,
          "theta_bin_rad", "[0.001, pi] rad", theta_bin_rad);
  require(std::isfinite(early_share) && early_share > 0.0 && early_share <= 1.0, "early_share",
          "(0, 1]", early_share);
  require(early_min_count >= 1, "early_min_count", ">= 1", early_min_count);
}

Denoiser::Denoiser(const DenoiserConfig& config) : config_(config) {
  config_.validate();
  cap_ = config_.max_count;
  bins_ = std::max(1, static_cast<int>(std::lround(kPi / config_.theta_bin_rad)));
  r2_ = config_.neighbour_radius_m * config_.neighbour_radius_m;
  p_.resize(cap_);
  theta_.resize(cap_);
  stamp_.resize(cap_);
  neighbours_.resize(cap_);
  bin_count_.resize(bins_);
  bin_c_.resize(bins_);
  bin_s_.resize(bins_);
  reset();
}

void Denoiser::reset() {
  head_ = count_ = rejected_ = 0;
  any_ = false;
  decision_.reset();
}

void Denoiser::evict_oldest() {
  const int s = head_;
  for (int i = 1; i < count_; ++i) {
    const int j = slot(i);
    if ((p_[j] - p_[s]).squaredNorm() <= r2_) --neighbours_[j];
  }
  head_ = (head_ + 1) % cap_;
  --count_;
}

int Denoiser::winner_slot() const {
  // most neighbours; ties go to the most recent
  int best = -1, best_n = -1;
  for (int i = 0; i < count_; ++i) {
    const int j = slot(i);
    if (neighbours_[j] >= best_n) {
      best_n = neighbours_[j];
      best = j;
    }
  }
  return best;
}

template <class In>
GraspCluster Denoiser::summarise(In in, std::vector<int>* members) const {
  GraspCluster out;
  std::fill(bin_count_.begin(), bin_count_.end(), 0.0);
  std::fill(bin_c_.begin(), bin_c_.end(), 0.0);
  std::fill(bin_s_.begin(), bin_s_.end(), 0.0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  const double bin_w = kPi / bins_;
  for (int i = 0; i < count_; ++i) {
    const int j = slot(i);
    if (!in(i, j)) continue;
    sum += p_[j];
    ++n;
    const int b = std::min(bins_ - 1, static_cast<int>(theta_[j] / bin_w));
    bin_count_[b] += 1.0;
    bin_c_[b] += std::cos(2.0 * theta_[j]);
    bin_s_[b] += std::sin(2.0 * theta_[j]);
    if (members) members->push_back(i);
  }
  out.size = n;
  out.share = count_ > 0 ? static_cast<double>(n) / count_ : 0.0;
  out.pose.p_WG = sum / std::max(1, n);
  // modal bin on the half circle; ties broken by the two neighbouring bins
  int mode = 0;
  double best = -1.0;
  for (int b = 0; b < bins_; ++b) {
    const double side =
        bins_ >= 3 ? bin_count_[(b + bins_ - 1) % bins_] + bin_count_[(b + 1) % bins_] : 0.0;
    const double score = bin_count_[b] * (2.0 * count_ + 1.0) + side;
    if (score > best) {
      best = score;
      mode = b;
    }
  }
  double cs = bin_c_[mode], sn = bin_s_[mode];
  if (bins_ >= 3) {
    const int lo = (mode + bins_ - 1) % bins_, hi = (mode + 1) % bins_;
    cs += bin_c_[lo] + bin_c_[hi];
    sn += bin_s_[lo] + bin_s_[hi];
  }
  out.pose.theta_rad = wrap_half_turn(0.5 * std::atan2(sn, cs));
  double sp = 0.0, st = 0.0;
  for (int i = 0; i < count_; ++i) {
    const int j = slot(i);
    if (!in(i, j)) continue;
    sp += (p_[j] - out.pose.p_WG).squaredNorm();
    const double d = undirected_angle_distance(theta_[j], out.pose.theta_rad);
    st += d * d;
  }
  out.position_spread_m = std::sqrt(sp / std::max(1, n));
  out.theta_spread_rad = std::sqrt(st / std::max(1, n));
  return out;
}

GraspCluster Denoiser::cluster_of(int c, std::vector<int>* members) const {
  return summarise([this, c](int, int j) { return (p_[j] - p_[c]).squaredNorm() <= r2_; }, members);
}

DenoiseUpdate Denoiser::add(const GraspPose& pose, double stamp_s) noexcept {
  DenoiseUpdate u;
  u.decided = decision_.has_value();
  if (!pose.p_WG.allFinite() || !std::isfinite(pose.theta_rad) || !std::isfinite(stamp_s)) {
    u.rejected = DenoiseReject::kNonFinite;
  } else if (any_ && stamp_s < last_stamp_) {
    u.rejected = DenoiseReject::kOutOfOrder;
  }
  if (u.rejected != DenoiseReject::kNone) {
    ++rejected_;
    u.best = best();
    return u;
  }
  if (!any_) first_stamp_ = stamp_s;
  any_ = true;
  last_stamp_ = stamp_s;
  // slide the window
  while (count_ > 0 && stamp_[head_] < stamp_s - config_.window_s) evict_oldest();
  if (count_ == cap_) evict_oldest();
  // insert with incremental neighbour counts
  const int s = slot(count_);
  p_[s] = pose.p_WG;
  theta_[s] = wrap_half_turn(pose.theta_rad);
  stamp_[s] = stamp_s;
  int nb = 0;
  for (int i = 0; i < count_; ++i) {
    const int j = slot(i);
    if ((p_[j] - pose.p_WG).squaredNorm() <= r2_) {
      ++neighbours_[j];
      ++nb;
    }
  }
  neighbours_[s] = nb;
  ++count_;

  u.best = cluster_of(winner_slot(), nullptr);
  if (!decision_) {
    const bool full = stamp_s - first_stamp_ >= config_.window_s;
    const bool early = config_.early_decision && u.best->size >= config_.early_min_count &&
                       u.best->share >= config_.early_share;
    if (full || early) {
      decision_ = DenoiseDecision{*u.best, !full, stamp_s - first_stamp_, count_};
      u.decided_now = true;
    }
  }
  u.decided = decision_.has_value();
  return u;
}

DenoiseUpdate Denoiser::add(const GraspProposal& proposal) noexcept {
  if (!proposal.pose) {
    DenoiseUpdate u;
    u.rejected = DenoiseReject::kNoPose;
    ++rejected_;
    u.best = best();
    u.decided = decision_.has_value();
    return u;
  }
  return add(*proposal.pose, proposal.stamp_s);
}

std::optional<GraspCluster> Denoiser::best() const {
  if (count_ == 0) return std::nullopt;
  return cluster_of(winner_slot(), nullptr);
}

std::optional<DenoiseDecision> Denoiser::decide_now(double stamp_s) {
  if (decision_) return decision_;
  if (count_ == 0) return std::nullopt;
  decision_ = DenoiseDecision{*best(), true, stamp_s - first_stamp_, count_};
  return decision_;
}

std::vector<GraspCluster> Denoiser::clusters() const {
  std::vector<GraspCluster> out;
  std::vector<char> taken(count_, 0);
  while (true) {
    // the unassigned proposal with most unassigned neighbours takes them
    int best_i = -1, best_n = -1;
    for (int i = 0; i < count_; ++i) {
      if (taken[i]) continue;
      int n = 0;
      for (int k = 0; k < count_; ++k)
        if (!taken[k] && k != i && (p_[slot(k)] - p_[slot(i)]).squaredNorm() <= r2_) ++n;
      if (n >= best_n) {
        best_n = n;
        best_i = i;
      }
    }
    if (best_i < 0) break;
    const int c = slot(best_i);
    std::vector<int> members;
    GraspCluster cl = summarise(
        [&](int i, int j) { return !taken[i] && (p_[j] - p_[c]).squaredNorm() <= r2_; }, &members);
    for (int i : members) taken[i] = 1;
    cl.members = std::move(members);
    out.push_back(std::move(cl));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const GraspCluster& a, const GraspCluster& b) { return a.size > b.size; });
  return out;
}

std::vector<std::pair<GraspPose, double>> Denoiser::window() const {
  std::vector<std::pair<GraspPose, double>> out;
  out.reserve(count_);
  for (int i = 0; i < count_; ++i) {
    const int j = slot(i);
    GraspPose g;
    g.p_WG = p_[j];
    g.theta_rad = theta_[j];
    out.emplace_back(g, stamp_[j]);
  }
  return out;
}

}  // namespace clearbag::control

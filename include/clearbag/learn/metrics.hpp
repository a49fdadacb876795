#pragma once
/// Grasp-prediction metrics at network resolution (64x36 pixels), as `clearbag eval` reports them.

#include <optional>
#include <vector>

#include "clearbag/core/grasp.hpp"
#include "clearbag/io/paper_dataset.hpp"

namespace clearbag::learn {

inline constexpr double kHitPositionPx = 4.0;  ///< a hit is closer than this [px at 64x36]
inline constexpr double kHitAngleDeg = 20.0;   ///< and within this angle [deg, undirected]

/// Distance [px] between a predicted pixel and the label's.
double position_error_px(const Eigen::Vector2d& uv_px, const GraspLabel& label);
/// Undirected angle error [deg, in [0, 90]]: 179° against 1° is 2°.
double angle_error_deg(double theta_image_rad, const GraspLabel& label);
/// Position error < kHitPositionPx and angle error < kHitAngleDeg.
bool is_hit(const GraspProposal& p, const GraspLabel& label);

/// Metrics over a set of frames.
struct Metrics {
  int frames = 0;             ///< frames evaluated
  int no_grasp = 0;           ///< frames where the planner proposed nothing (counted as misses,
                              ///< left out of the error means and median)
  double mean_px = 0;         ///< mean position error of the best proposal [px at 64x36]
  double median_px = 0;       ///< its median [px]
  double mean_angle_deg = 0;  ///< mean undirected angle error of the best proposal [deg]
  double hit_rate = 0;        ///< fraction of frames whose best proposal is a hit
  std::optional<double> top3_hit_rate;  ///< fraction with a hit among the first three proposals
                                        ///< (only for planners that rank several)
};

/// The geometric median [px] of a probability map over a `width` x `height` pixel grid (row-major,
/// non-negative weights, not all zero): the point of least expected distance to a pixel drawn from
/// the map, by Weiszfeld's iteration from the weighted mean. Throws InputError on a bad map.
Eigen::Vector2d geometric_median_px(const float* prob, int width, int height);

/// One pick of greedy_coverage_px: a pixel and the probability it newly covers.
struct CoveragePick {
  Eigen::Vector2d uv_px;  ///< a pixel centre [px]
  double mass = 0;        ///< probability within radius_px of it not inside earlier picks' discs
};
/// Up to `k` pixels of a probability map (`width` x `height`, row-major, non-negative) picked
/// greedily to cover the most probability: each is the first pixel (row-major) whose disc of
/// `radius_px` (pixel centres closer than that) holds the most mass not already inside the discs
/// of the picks before it. With the hit radius, the sum of the first n masses is the map's
/// probability that the grasp lies within hit distance of one of them, and greedy picking is the
/// standard (1 - 1/e)-optimal way to maximise it. Stops early once nothing is left to cover.
/// Throws InputError on a bad map or radius.
std::vector<CoveragePick> greedy_coverage_px(const float* prob, int width, int height, int k,
                                             double radius_px = kHitPositionPx);

/// Metrics of ranked predictions (one list per frame, pixels at 64x36, best first) against labels.
/// `multi_modal` decides whether top3_hit_rate is filled. Throws InputError when the sizes differ.
Metrics compute_metrics(const std::vector<std::vector<GraspProposal>>& predictions,
                        const std::vector<GraspLabel>& labels, bool multi_modal);

}  // namespace clearbag::learn

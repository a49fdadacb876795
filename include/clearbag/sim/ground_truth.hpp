#pragma once
/// Ground-truth labels of the simulated bag: what lies under a point, how high the film is.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace clearbag::sim {

/// Distance [m] from p to the closed polyline `ring` (points in the table plane, the last joined to
/// the first), e.g. the bag's seal ring; 1e9 for an empty ring.
double distance_to_closed_polyline(const std::vector<Eigen::Vector2d>& ring,
                                   const Eigen::Vector2d& p);

/// What is under a world point, by ground truth.
enum class SpotLabel { kOffBag, kFlat, kCrease, kEdge, kBall };
std::string to_string(SpotLabel s);

/// Heights of the film particles above the table [m].
struct FilmHeightStats {
  double min_m = 0, median_m = 0, max_m = 0;
  double fraction_above_lift = 0;  ///< share of particles above the lift height asked for
};

}  // namespace clearbag::sim

#pragma once
/// rviz markers (visualization_msgs/MarkerArray) for what the pipeline sees and decides, in the
/// base frame: the vision node's proposals, the de-noiser's clusters and its decision, and the
/// robot cell (table top and workspace box). config/clearbag.rviz shows them.
///
/// A grasp is drawn as its grasp line (x_G, along which the fingers do NOT close: the crease to
/// pinch), grasp_line_m long, through p_WG, plus a sphere at p_WG. Every array begins with a
/// DELETEALL of its namespace's markers, so a shorter list leaves nothing stale behind.

#include <visualization_msgs/MarkerArray.h>

#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/core/grasp.hpp"

namespace clearbag::ros {

inline constexpr double kGraspLineM = 0.06;  ///< drawn length of a grasp line [m]

/// One marker per proposal with a pose (namespace "proposals"): rank 0 green, the others orange,
/// fainter by rank. Proposals without a pose (or non-finite) are skipped.
visualization_msgs::MarkerArray proposal_markers(const std::vector<GraspProposal>& proposals,
                                                 const std::string& frame_id, double stamp_s);

/// The de-noiser's window as clusters (namespace "clusters": one SPHERE_LIST per cluster, biggest
/// first, colours cycling) and its decision (namespace "decision": the grasp line and a larger
/// sphere, red), the cell's table top (namespace "cell": a thin box) and workspace box (its edges).
visualization_msgs::MarkerArray control_markers(const control::Denoiser& denoiser,
                                                const control::RobotCell& cell,
                                                const std::string& frame_id, double stamp_s);

}  // namespace clearbag::ros

#pragma once
/// The calibration pose list: the joint angles the arm visits to take the hand-eye views, and
/// the check that runs before anything moves.
///
/// The file (JSON, docs/calibration.md):
///
///   {"poses": [{"q_rad": [j0, j1, j2, j3, j4, j5, j6]}, ...]}
///
/// Poses are joint angles right_j0..right_j6 (read from /robot/joint_states with the arm jogged
/// there by hand), so the path between two poses is known before the motion: the homing
/// controller moves along the straight line in joint space (its scaling keeps the direction).
/// check_calibration_path samples that line and refuses a path on which a joint leaves its limits
/// (less a margin) or the tool point E leaves the robot cell's workspace box or goes below its
/// floor.

#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/control/robot_cell.hpp"

namespace clearbag::calib {

/// Reads the pose list. Throws InputError naming the file and the pose for an unreadable file, a
/// pose without 7 finite joint angles, or an empty list.
std::vector<JointVector> read_calibration_poses(const std::string& path);

/// Settings of the check.
struct PathCheckOptions {
  double joint_margin_rad = 0.02;  ///< a pose must stay this far inside each joint limit [rad]
  double max_step_rad = 0.01;      ///< joint-space sampling of a segment [rad] (> 0)
};

/// Why the path q_start -> poses[0] -> poses[1] -> ... may not be driven, or nullopt when every
/// sample is inside the joint limits (less the margin), the workspace box and above the floor.
/// The text names the pose ("pose 3 of 12: ...", numbered from 1) or the segment. Without
/// q_start only the poses and the segments between them are checked (at load, before the arm's
/// state is known).
std::optional<std::string> check_calibration_path(const control::ArmModel& model,
                                                  const control::RobotCell& cell,
                                                  const std::optional<JointVector>& q_start,
                                                  const std::vector<JointVector>& poses,
                                                  const PathCheckOptions& options = {});

}  // namespace clearbag::calib

#pragma once
/// The capture model's state: which film particles the fingertip pads hold, and how they slide.
/// The model itself is in src/sim/capture_model.cpp (docs/sim.md, "capture model").

#include <Eigen/Core>
#include <vector>

namespace clearbag::sim {

/// One film particle held by a fingertip pad (the capture model's attachment).
struct Anchor {
  int particle = -1;                               ///< index into the bag layout
  int finger = 0;                                  ///< 0 left, 1 right
  Eigen::Vector3d p_F = Eigen::Vector3d::Zero();   ///< anchor point in the finger body frame [m]
  double force_cap_n = 0;                          ///< Coulomb limit of this attachment [N]
  bool bead = false;                               ///< caught as part of the sealed border bead
  Eigen::Vector3d p_F0 = Eigen::Vector3d::Zero();  ///< p_F at the catch (how far it slid since) [m]
};

/// The state of the capture model (see docs/sim.md, "capture model").
struct CaptureState {
  bool decided = false;         ///< the catch was decided during the current closing
  bool captured = false;        ///< film was caught at that closure
  double gap_at_capture_m = 0;  ///< finger gap when decided [m]
  double decided_at_s = 0;  ///< sim time of the decision [s] (a ball between the faces delays it)
  double max_ridge_height_m = 0;  ///< highest film between the faces at the decision [m]
  int n_caught = 0;               ///< particles attached at the decision
  int n_slipped = 0;              ///< attachments released since (slip)
  std::vector<Anchor> anchors;    ///< attachments still holding
  /// Drag fold (CaptureParams::drag_fold): how far each sole travelled toward the other while
  /// pressing film that it drags (tip friction above the film's) during the current closing [m],
  /// the film particles it pressed last, and the fold height at the decision [m].
  double drag_m[2] = {0, 0};
  std::vector<int> pressed[2];
  double fold_height_m = 0;
  /// Heights above lying film of the non-border particles between the faces at the decision [m]
  /// (which of them h_min lets through: for sensitivity checks).
  std::vector<double> zone_heights_m;
  /// Diagnostics of the holding (read only; they change nothing): the largest ratio of an
  /// anchor's spring-damper force to its Coulomb cap since the catch (>= 1: it slid that step),
  /// the steps with some anchor sliding, and the farthest any anchor slid along its face [m].
  double max_load_to_cap = 0;
  long slide_steps = 0;
  double max_slide_m = 0;
};

}  // namespace clearbag::sim

#pragma once
/// What a recorded simulated trial writes (demo, `sim trial --record DIR`) and the plots behind it:
/// the deciding frame, the planner's overlay, the de-noiser's window, a strip (and video) of the
/// grasp rendered every strip_period_s of sim time.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clearbag/control/executor.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/trials/closed_loop.hpp"

namespace clearbag::sim {
class Renderer;
class World;
}  // namespace clearbag::sim

namespace clearbag::trials {

/// What a recorded trial writes.
struct TrialRecording {
  std::string dir;              ///< output folder ("" = no recording)
  double strip_period_s = 1.0;  ///< sim time between frames of the grasp strip [s]
  int strip_width_px = 320;     ///< width of one strip tile [px]
};

/// Plot of the de-noiser's window (grasp points in W, coloured by cluster, the decision as a
/// cross with its angle) as a BGR image of size_px x size_px.
cv::Mat draw_clusters_plot(const PerceptionResult& perception, int size_px = 600);

/// frame.png (the deciding frame), overlay.png (the paper-style planner overlay) and clusters.png
/// into dir; nothing when perception saw no frame.
void write_perception_images(const std::string& dir, GraspPlanner& planner,
                             const PerceptionResult& perception);

/// Renders the world every strip_period_s of sim time while the executor runs, as strip tiles.
class StripRecorder {
 public:
  StripRecorder(const sim::World& world, sim::Renderer& renderer, const TrialRecording& recording,
                std::uint64_t seed);
  /// One executing cycle (a control::CycleObserver).
  void operator()(const control::ExecutorCommand& cmd, const JointState& state);
  /// strip.png and, when OpenCV can write it, grasp.avi (MJPG) into the recording's dir.
  void write() const;
  double wall_s() const { return wall_s_; }  ///< wall time spent rendering tiles [s]

 private:
  const sim::World& world_;
  sim::Renderer& renderer_;
  TrialRecording rec_;
  std::uint64_t seed_;
  double next_tile_s_;
  double wall_s_ = 0.0;
  std::vector<cv::Mat> tiles_;
};

}  // namespace clearbag::trials

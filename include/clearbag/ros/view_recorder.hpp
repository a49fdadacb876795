#pragma once
/// The calibration views' ROS side: the newest colour frame and camera_info, written on request
/// as DIR/view_NN.png with DIR/views.json, the folder `clearbag calibrate hand-eye --folder`
/// reads (docs/calibration.md, section 3).
///
/// A view takes the first colour frame that arrives after the request (the arm has been still
/// for settle_s by then, so that frame was exposed with the arm at rest). views.json is rewritten
/// (atomically) after every view: an interrupted run leaves a usable folder of the views so far.

#include <ros/node_handle.h>

#include <memory>

#include "clearbag/ros/calibration_views.hpp"

namespace clearbag::ros {

class RosViewRecorder final : public ViewSink {
 public:
  /// Creates config.output_dir (InputError naming it when it cannot) and subscribes to
  /// config.color_topic and config.info_topic on nh.
  RosViewRecorder(::ros::NodeHandle nh, const CalibrationViewsConfig& config);
  ~RosViewRecorder() override;
  /// kFailed when no frame (or no camera_info) arrived within frame_timeout_s of the request,
  /// when the frame cannot be decoded, or when a file cannot be written.
  Status record(std::size_t index, const JointState& state, const Eigen::Isometry3d& X_WH,
                std::string& why) override;
  /// Starts an empty views.json (InputError when it cannot be written).
  void restart() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clearbag::ros

#pragma once
/// A clearbag::Camera fed by ROS image topics (a RealSense driver, the sim node, or rosbag play).
///
/// Subscribes to the colour and depth topics, pairs them by header stamp with message_filters'
/// ApproximateTime policy (pairs further apart than max_skew_s are never formed), and keeps only
/// the newest pair: a slow consumer skips frames instead of queueing them, so it always plans on
/// the latest image and never falls behind. camera_info, when published, supplies the intrinsics.
/// The callbacks run on the caller's ROS spinner (e.g. a ros::AsyncSpinner); next_frame() never
/// waits longer than its timeout.

#include <ros/node_handle.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

#include "clearbag/io/camera.hpp"
#include "clearbag/ros/ros_config.hpp"

namespace clearbag::ros {

/// Counters since construction.
struct RosCameraStats {
  std::uint64_t color_received = 0;   ///< colour messages
  std::uint64_t depth_received = 0;   ///< depth messages
  std::uint64_t pairs = 0;            ///< synchronised colour(+depth) pairs formed
  std::uint64_t delivered = 0;        ///< frames returned by next_frame()
  std::uint64_t superseded = 0;       ///< pairs replaced by a newer one before anyone took them
  std::uint64_t dropped_stale = 0;    ///< pairs older than max_frame_age_s when taken
  std::uint64_t dropped_invalid = 0;  ///< pairs that failed conversion or validation
  std::uint64_t waited_for_info =
      0;  ///< pairs held until the first camera_info arrived (config wait_for_info)
  /// Colour frames that found no depth partner within max_skew_s (color_received - pairs, less the
  /// at most queue_size frames still waiting in the synchroniser).
  std::uint64_t unsynced() const { return color_received > pairs ? color_received - pairs : 0; }
};

/// The RealSense (or the sim node) through ROS topics as a Camera: synchronised colour + depth
/// pairs with the camera model.
class RosCamera final : public Camera {
 public:
  /// nh: node handle whose callback queue the topics use (the spinner must serve it). model: how
  /// frames map to W (built when the first frame or camera_info arrives). wait_timeout_s: how long
  /// next_frame() waits for a new pair [s] (0 = do not wait). Throws ConfigError for a bad config.
  RosCamera(::ros::NodeHandle nh, RosCameraConfig config, CameraModelConfig model = {},
            double wait_timeout_s = 0.0);
  ~RosCamera() override;

  /// The newest pair not yet returned, converted and validated; nullopt when no new pair arrived
  /// within the wait timeout, or when the pair was stale or invalid (counted in stats()). With
  /// config wait_for_info, also nullopt while no camera_info has arrived (within the wait
  /// timeout): the pair is kept for the next call.
  std::optional<RgbdFrame> next_frame() override;
  std::string name() const override { return "ros:" + config_.color_topic; }

  RosCameraStats stats() const;
  /// Seconds since the newest pair arrived (infinity before the first one).
  double seconds_since_last_pair() const;
  /// The message of the last invalid pair (empty when none), for logs.
  std::string last_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RosCameraConfig config_;
};

/// Seconds on a monotonic clock (steady_clock), the time base of the adapters' ages and timeouts.
double steady_now_s();

}  // namespace clearbag::ros

#pragma once
/// A clearbag::Camera that replays the camera topics of a rosbag file (recorded with
/// launch/record.launch or any RealSense recording): colour + depth paired by header stamp
/// (nearest within max_skew_s), the first recorded camera_info for the intrinsics. Colour and
/// depth are read as two streams merged by header stamp, one message at a time, so a topic that
/// was recorded late still pairs and bags larger than memory replay fine. No ROS master needed.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "clearbag/io/camera.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/ros/ros_config.hpp"

namespace clearbag::ros {

/// Counters of a replay.
struct BagCameraStats {
  std::uint64_t color_messages = 0, depth_messages = 0;
  std::uint64_t frames = 0;    ///< frames returned
  std::uint64_t unsynced = 0;  ///< colour messages with no depth within max_skew_s
  std::uint64_t invalid = 0;   ///< pairs that failed conversion or validation (skipped)
};

/// A recorded ROS bag as a Camera: the colour and depth pairs of the run, in order (offline
/// `clearbag detect --bag`).
class BagCamera final : public Camera {
 public:
  /// Opens the bag. Topics, use_depth and max_skew_s come from `topics`; `model` maps pixels to W
  /// (built from the first frame, and the recorded camera_info for "pinhole"). Throws InputError
  /// naming the file when it cannot be opened, or the topic when the bag has no colour messages
  /// (or no depth messages while use_depth).
  BagCamera(const std::string& path, RosCameraConfig topics = {}, CameraModelConfig model = {});
  ~BagCamera() override;

  /// The next frame in bag order; nullopt at the end of the bag. Invalid pairs are skipped and
  /// counted (last_error() tells why).
  std::optional<RgbdFrame> next_frame() override;
  std::string name() const override { return "bag:" + path_; }

  const BagCameraStats& stats() const { return stats_; }
  const std::string& last_error() const { return last_error_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  BagCameraStats stats_;
  std::string last_error_;
};

/// What detect_bag() saw.
struct BagDetectSummary {
  std::uint64_t frames = 0, found = 0;  ///< frames planned, frames with a grasp
  std::map<std::string, int> no_grasp;  ///< no-grasp reasons and their counts
  BagCameraStats camera;
};

/// `clearbag detect --bag FILE`: replays the camera topics of a bag through a planner, offline.
/// prepare(frame) runs before planning (e.g. the CLI attaches its --camera model); on_result is
/// called for every frame with its index. Throws InputError for a bad file (see BagCamera).
BagDetectSummary detect_bag(
    const std::string& path, GraspPlanner& planner, const RosCameraConfig& topics,
    const std::function<void(RgbdFrame&)>& prepare,
    const std::function<void(const RgbdFrame&, const PlanResult&, std::size_t)>& on_result);

}  // namespace clearbag::ros

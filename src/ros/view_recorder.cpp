#include "clearbag/ros/view_recorder.hpp"

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/ros_camera.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace clearbag::ros {

struct RosViewRecorder::Impl {
  CalibrationViewsConfig config;
  ::ros::Subscriber color_sub, info_sub;
  std::mutex mutex;
  sensor_msgs::ImageConstPtr image;  ///< the newest frame
  double image_arrived_s = -1e300;   ///< steady clock
  std::optional<json> camera_info;
  // The request in progress.
  std::optional<std::size_t> requested;
  double requested_s = 0.0;
  json views = json::array();

  void write_index() const {
    json index;
    index["camera_info"] = camera_info ? *camera_info : json(nullptr);
    index["board"] = {{"squares_x", config.board_squares_x},
                      {"squares_y", config.board_squares_y},
                      {"square_m", config.board_square_m},
                      {"marker_m", config.board_marker_m}};
    index["views"] = views;
    write_file_atomically((fs::path(config.output_dir) / "views.json").string(),
                          index.dump(2) + "\n");
  }
};

RosViewRecorder::RosViewRecorder(::ros::NodeHandle nh, const CalibrationViewsConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  std::error_code ec;
  fs::create_directories(config.output_dir, ec);
  if (ec || !fs::is_directory(config.output_dir))
    throw InputError("calibration_views/output_dir " + config.output_dir + ": cannot be created" +
                     (ec ? " (" + ec.message() + ")" : std::string()));
  Impl* d = impl_.get();
  d->color_sub =
      nh.subscribe<sensor_msgs::Image>(config.color_topic, 1,
                                       boost::function<void(const sensor_msgs::ImageConstPtr&)>(
                                           [d](const sensor_msgs::ImageConstPtr& m) {
                                             std::lock_guard<std::mutex> lock(d->mutex);
                                             d->image = m;
                                             d->image_arrived_s = steady_now_s();
                                           }));
  d->info_sub = nh.subscribe<sensor_msgs::CameraInfo>(
      config.info_topic, 1,
      boost::function<void(const sensor_msgs::CameraInfoConstPtr&)>(
          [d](const sensor_msgs::CameraInfoConstPtr& m) {
            json info{{"K", std::vector<double>(m->K.begin(), m->K.end())},
                      {"D", m->D},
                      {"width", m->width},
                      {"height", m->height},
                      {"frame_id", m->header.frame_id}};
            std::lock_guard<std::mutex> lock(d->mutex);
            d->camera_info = std::move(info);
          }));
}

RosViewRecorder::~RosViewRecorder() = default;

void RosViewRecorder::restart() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->views = json::array();
  impl_->requested.reset();
  impl_->write_index();
}

ViewSink::Status RosViewRecorder::record(std::size_t index, const JointState& state,
                                         const Eigen::Isometry3d& X_WH, std::string& why) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mutex);
  const double now = steady_now_s();
  if (d.requested != index) {
    d.requested = index;
    d.requested_s = now;
  }
  if (d.image_arrived_s <= d.requested_s || !d.camera_info) {
    if (now - d.requested_s <= d.config.frame_timeout_s) return Status::kPending;
    why = !d.camera_info ? "no camera_info on " + d.config.info_topic
                         : "no colour frame on " + d.config.color_topic;
    why += " within " + std::to_string(d.config.frame_timeout_s) + " s";
    return Status::kFailed;
  }
  const sensor_msgs::ImageConstPtr image = d.image;
  d.requested.reset();
  lock.unlock();
  char name[32];
  std::snprintf(name, sizeof name, "view_%02zu.png", index);
  try {
    const cv::Mat bgr = color_from_message(*image, d.config.color_topic);
    const std::string path = (fs::path(d.config.output_dir) / name).string();
    if (!cv::imwrite(path, bgr)) throw InputError(path + ": cannot be written");
    const Eigen::Quaterniond q_WH(X_WH.linear());
    json view{{"image", name},
              {"q_rad", std::vector<double>(state.q_rad.data(), state.q_rad.data() + kArmDof)},
              {"p_WE_m", {X_WH.translation().x(), X_WH.translation().y(), X_WH.translation().z()}},
              {"quaternion_WE_wxyz", {q_WH.w(), q_WH.x(), q_WH.y(), q_WH.z()}},
              {"joint_state_stamp_s", state.stamp_s},
              {"image_stamp_s", image->header.stamp.toSec()}};
    lock.lock();
    d.views.push_back(std::move(view));
    d.write_index();
  } catch (const InputError& e) {
    why = e.what();
    return Status::kFailed;
  }
  return Status::kRecorded;
}

}  // namespace clearbag::ros

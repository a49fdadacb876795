#include "clearbag/ros/ros_camera.hpp"

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>

#include <chrono>
#include <limits>
#ifdef CLEARBAG_HAVE_TF2
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#endif

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"

namespace clearbag::ros {

double steady_now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

using ImagePtr = sensor_msgs::ImageConstPtr;
using SyncPolicy =
    message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image>;
using ExactPolicy =
    message_filters::sync_policies::ExactTime<sensor_msgs::Image, sensor_msgs::Image>;

struct RosCamera::Impl {
  RosCameraConfig config;
  CameraModelConfig model_config;
  double wait_timeout_s = 0.0;

  // Subscriptions (colour through message_filters in both modes, so counting is uniform).
  std::unique_ptr<message_filters::Subscriber<sensor_msgs::Image>> color_sub, depth_sub;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_sync;
  ::ros::Subscriber info_sub;

  mutable std::mutex mutex;
  std::condition_variable new_pair;
  ImagePtr color, depth;  // the newest untaken pair (color null = none)
  double pair_received_s = -std::numeric_limits<double>::infinity();
  sensor_msgs::CameraInfoConstPtr info;
  std::shared_ptr<const CameraModel> camera_model;
  int model_width = 0, model_height = 0;
  bool model_has_intrinsics = false;
  RosCameraStats stats;
  std::string last_error;
  bool pair_waited = false;  // the untaken pair has been counted in stats.waited_for_info
  // The camera pose: configured once, or (pose_source tf) looked up until found, then kept (the
  // camera is fixed in the base frame).
  std::optional<Eigen::Isometry3d> X_WC;
#ifdef CLEARBAG_HAVE_TF2
  std::unique_ptr<tf2_ros::Buffer> tf_buffer;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener;
#endif

  // X_WC for a frame from camera frame_id; throws InputError when TF has none yet.
  Eigen::Isometry3d camera_pose(const std::string& frame_id) {
    if (X_WC) return *X_WC;
#ifdef CLEARBAG_HAVE_TF2
    if (tf_buffer) {
      if (frame_id.empty())
        throw InputError("camera_model.pose_source tf: the colour image has no frame_id");
      geometry_msgs::TransformStamped t;
      try {
        t = tf_buffer->lookupTransform(model_config.base_frame, frame_id, ::ros::Time(0));
      } catch (const std::exception& e) {
        throw InputError("camera_model.pose_source tf: no transform " + model_config.base_frame +
                         " -> " + frame_id + " yet (" + e.what() + ")");
      }
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      const auto& r = t.transform.rotation;
      const auto& p = t.transform.translation;
      X.linear() = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
      X.translation() = Eigen::Vector3d(p.x, p.y, p.z);
      if (!X.matrix().allFinite())
        throw InputError("camera_model.pose_source tf: the transform is not finite");
      X_WC = X;
      return X;
    }
#endif
    throw InputError("camera_model: no camera pose");
  }

  void on_pair(const ImagePtr& c, const ImagePtr& d) {
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.pairs;
    if (color) ++stats.superseded;
    color = c;
    depth = d;
    pair_waited = false;
    pair_received_s = steady_now_s();
    new_pair.notify_all();
  }
};

RosCamera::RosCamera(::ros::NodeHandle nh, RosCameraConfig config, CameraModelConfig model,
                     double wait_timeout_s)
    : impl_(std::make_unique<Impl>()), config_(std::move(config)) {
  config_.validate();
  model.validate();
  Impl& m = *impl_;
  m.config = config_;
  m.model_config = std::move(model);
  m.wait_timeout_s = wait_timeout_s;
  if (m.model_config.model == "pinhole") {
    m.X_WC = m.model_config.configured_X_WC();  // nullopt for tf
#ifdef CLEARBAG_HAVE_TF2
    if (!m.X_WC) {
      m.tf_buffer = std::make_unique<tf2_ros::Buffer>();
      m.tf_listener = std::make_unique<tf2_ros::TransformListener>(*m.tf_buffer, nh);
    }
#endif
  }
  const uint32_t q = static_cast<uint32_t>(config_.queue_size);
  m.color_sub =
      std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(nh, config_.color_topic, q);
  m.color_sub->registerCallback(boost::function<void(const ImagePtr&)>([this](const ImagePtr&) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    ++impl_->stats.color_received;
  }));
  if (config_.use_depth) {
    m.depth_sub = std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(
        nh, config_.depth_topic, q);
    m.depth_sub->registerCallback(boost::function<void(const ImagePtr&)>([this](const ImagePtr&) {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      ++impl_->stats.depth_received;
    }));
    if (config_.sync == "exact") {
      m.exact_sync = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(
          ExactPolicy(q), *m.color_sub, *m.depth_sub);
      m.exact_sync->registerCallback(&Impl::on_pair, impl_.get());
    } else {
      m.sync = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(
          SyncPolicy(q), *m.color_sub, *m.depth_sub);
      m.sync->getPolicy()->setMaxIntervalDuration(::ros::Duration(config_.max_skew_s));
      m.sync->registerCallback(&Impl::on_pair, impl_.get());
    }
  } else {
    m.color_sub->registerCallback(boost::function<void(const ImagePtr&)>(
        [this](const ImagePtr& c) { impl_->on_pair(c, nullptr); }));
  }
  if (!config_.info_topic.empty()) {
    m.info_sub = nh.subscribe<sensor_msgs::CameraInfo>(
        config_.info_topic, 1,
        boost::function<void(const sensor_msgs::CameraInfoConstPtr&)>(
            [this](const sensor_msgs::CameraInfoConstPtr& info) {
              std::lock_guard<std::mutex> lock(impl_->mutex);
              impl_->info = info;
              impl_->new_pair.notify_all();  // a pair held for its camera_info (wait_for_info)
            }));
  }
}

RosCamera::~RosCamera() {
  // Unsubscribe before the members the callbacks touch go away.
  impl_->info_sub.shutdown();
  impl_->sync.reset();
  impl_->exact_sync.reset();
  if (impl_->depth_sub) impl_->depth_sub->unsubscribe();
  impl_->color_sub->unsubscribe();
}

std::optional<RgbdFrame> RosCamera::next_frame() {
  Impl& m = *impl_;
  ImagePtr color, depth;
  sensor_msgs::CameraInfoConstPtr info;
  double received_s;
  {
    std::unique_lock<std::mutex> lock(m.mutex);
    if (!m.color && m.wait_timeout_s > 0)
      m.new_pair.wait_for(lock, std::chrono::duration<double>(m.wait_timeout_s),
                          [&] { return m.color != nullptr; });
    if (!m.color) return std::nullopt;
    if (config_.wait_for_info && !m.info) {
      // Lock-step: the first pair can overtake the (latched) camera_info, which comes on its own
      // connection; planned without intrinsics it would give no pose. Hold it until the info is in.
      if (!m.pair_waited) ++m.stats.waited_for_info;
      m.pair_waited = true;
      if (m.wait_timeout_s > 0)
        m.new_pair.wait_for(lock, std::chrono::duration<double>(m.wait_timeout_s),
                            [&] { return m.info != nullptr; });
      if (!m.info) return std::nullopt;  // the pair stays for the next call
    }
    color.swap(m.color);
    depth.swap(m.depth);
    info = m.info;
    received_s = m.pair_received_s;
    if (steady_now_s() - received_s > config_.max_frame_age_s) {
      ++m.stats.dropped_stale;
      return std::nullopt;
    }
  }
  // Conversion outside the lock: the callbacks keep running meanwhile.
  try {
    const bool pinhole = m.model_config.model == "pinhole";
    RgbdFrame frame =
        frame_from_messages(*color, depth.get(), info.get(), config_.color_topic, pinhole);
    std::lock_guard<std::mutex> lock(m.mutex);
    const bool has_K = frame.intrinsics.has_value();
    if (!m.camera_model || m.model_width != frame.width() || m.model_height != frame.height() ||
        (has_K && !m.model_has_intrinsics)) {
      std::optional<Eigen::Isometry3d> X_WC;
      if (pinhole && has_K) X_WC = m.camera_pose(frame.frame_id);
      m.camera_model = m.model_config.make(has_K ? &*frame.intrinsics : nullptr, frame.width(),
                                           frame.height(), X_WC);
      m.model_width = frame.width();
      m.model_height = frame.height();
      m.model_has_intrinsics = has_K;
    }
    frame.camera_model = m.camera_model;
    ++m.stats.delivered;
    return frame;
  } catch (const InputError& e) {
    std::lock_guard<std::mutex> lock(m.mutex);
    ++m.stats.dropped_invalid;
    m.last_error = e.what();
    return std::nullopt;
  }
}

RosCameraStats RosCamera::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

double RosCamera::seconds_since_last_pair() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return steady_now_s() - impl_->pair_received_s;
}

std::string RosCamera::last_error() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->last_error;
}

}  // namespace clearbag::ros

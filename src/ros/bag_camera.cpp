#include "clearbag/ros/bag_camera.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <vector>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"

namespace clearbag::ros {

struct BagCamera::Impl {
  RosCameraConfig topics;
  CameraModelConfig model_config;
  rosbag::Bag bag;
  // One view per topic, merged by header stamp: robust to one topic being recorded late.
  std::unique_ptr<rosbag::View> color_view, depth_view;
  rosbag::View::iterator color_it, depth_it;
  sensor_msgs::ImageConstPtr depth;  // current depth candidate (null = read the next)
  sensor_msgs::CameraInfoConstPtr info;
  std::shared_ptr<const CameraModel> camera_model;

  static double stamp(const sensor_msgs::ImageConstPtr& m) { return m->header.stamp.toSec(); }

  // The next image of a view (skipping messages of another type); null at the end.
  static sensor_msgs::ImageConstPtr next(rosbag::View& view, rosbag::View::iterator& it,
                                         std::uint64_t& count) {
    while (it != view.end()) {
      sensor_msgs::ImageConstPtr p = it->instantiate<sensor_msgs::Image>();
      ++it;
      if (p) {
        ++count;
        return p;
      }
    }
    return nullptr;
  }
};

BagCamera::BagCamera(const std::string& path, RosCameraConfig topics, CameraModelConfig model)
    : impl_(std::make_unique<Impl>()), path_(path) {
  topics.validate();
  model.validate();
  Impl& m = *impl_;
  m.topics = std::move(topics);
  m.model_config = std::move(model);
  try {
    m.bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot open as a rosbag: " + e.what());
  }
  auto view_of = [&](const std::string& topic) {
    return std::make_unique<rosbag::View>(m.bag,
                                          rosbag::TopicQuery(std::vector<std::string>{topic}));
  };
  m.color_view = view_of(m.topics.color_topic);
  if (m.color_view->size() == 0)
    throw InputError(path + ": no messages on the colour topic " + m.topics.color_topic);
  m.color_it = m.color_view->begin();
  if (m.topics.use_depth) {
    m.depth_view = view_of(m.topics.depth_topic);
    if (m.depth_view->size() == 0)
      throw InputError(path + ": no messages on the depth topic " + m.topics.depth_topic +
                       " (set use_depth false for colour only)");
    m.depth_it = m.depth_view->begin();
  }
  if (!m.topics.info_topic.empty()) {
    auto info_view = view_of(m.topics.info_topic);
    for (const rosbag::MessageInstance& msg : *info_view)
      if ((m.info = msg.instantiate<sensor_msgs::CameraInfo>())) break;  // the first one
  }
}

BagCamera::~BagCamera() = default;

std::optional<RgbdFrame> BagCamera::next_frame() {
  Impl& m = *impl_;
  const double skew = m.topics.max_skew_s;
  while (sensor_msgs::ImageConstPtr color =
             Impl::next(*m.color_view, m.color_it, stats_.color_messages)) {
    sensor_msgs::ImageConstPtr partner;
    if (m.topics.use_depth) {
      const double tc = Impl::stamp(color);
      // Skip depths too old for this colour image.
      while (true) {
        if (!m.depth) m.depth = Impl::next(*m.depth_view, m.depth_it, stats_.depth_messages);
        if (!m.depth || Impl::stamp(m.depth) >= tc - skew) break;
        m.depth.reset();
      }
      if (!m.depth || Impl::stamp(m.depth) > tc + skew) {
        ++stats_.unsynced;  // no depth within max_skew_s
        continue;
      }
      // Take the closest of the depths within the window.
      while (true) {
        sensor_msgs::ImageConstPtr after =
            Impl::next(*m.depth_view, m.depth_it, stats_.depth_messages);
        if (after && std::abs(Impl::stamp(after) - tc) < std::abs(Impl::stamp(m.depth) - tc)) {
          m.depth = after;
          continue;
        }
        partner = m.depth;
        m.depth = after;  // the next candidate (may be null at the end)
        break;
      }
    }
    try {
      RgbdFrame frame = frame_from_messages(*color, partner.get(), m.info.get(),
                                            path_ + " " + m.topics.color_topic);
      if (!m.camera_model || m.camera_model->width_px() != frame.width() ||
          m.camera_model->height_px() != frame.height())
        m.camera_model = m.model_config.make(frame.intrinsics ? &*frame.intrinsics : nullptr,
                                             frame.width(), frame.height());
      frame.camera_model = m.camera_model;
      ++stats_.frames;
      return frame;
    } catch (const InputError& e) {
      ++stats_.invalid;
      last_error_ = e.what();
    }
  }
  return std::nullopt;
}

BagDetectSummary detect_bag(
    const std::string& path, GraspPlanner& planner, const RosCameraConfig& topics,
    const std::function<void(RgbdFrame&)>& prepare,
    const std::function<void(const RgbdFrame&, const PlanResult&, std::size_t)>& on_result) {
  CameraModelConfig no_model;
  no_model.model = "none";
  BagCamera camera(path, topics, no_model);
  BagDetectSummary summary;
  while (std::optional<RgbdFrame> frame = camera.next_frame()) {
    if (prepare) prepare(*frame);
    const PlanResult r = planner.plan(*frame);
    if (r.found())
      ++summary.found;
    else
      ++summary.no_grasp[r.no_grasp_reason];
    if (on_result) on_result(*frame, r, summary.frames);
    ++summary.frames;
  }
  summary.camera = camera.stats();
  return summary;
}

}  // namespace clearbag::ros

// clearbag_vision_node: camera topics in, grasp proposals and a debug overlay out.
//
// The camera callbacks run on their own spinner thread and keep only the newest colour+depth
// pair, so the planning loop (this thread, at rate_hz) always works on the latest frame and never
// blocks them; stale, unsynchronised and invalid frames are dropped and counted (the counters
// ride on every proposals message). Parameters: see config/ros.yaml (vision_node section).
#include <clearbag_msgs/GraspProposalArray.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/debug_overlay.hpp"
#include "clearbag/ros/markers.hpp"
#include "clearbag/ros/ros_camera.hpp"
#include "clearbag/ros/ros_config.hpp"

namespace cr = clearbag::ros;

int main(int argc, char** argv) {
  ros::init(argc, argv, "clearbag_vision_node");
  ros::NodeHandle nh, pnh("~");
  cr::VisionNodeConfig config;
  std::unique_ptr<clearbag::GraspPlanner> planner;
  try {
    config = cr::load_vision_node_config(pnh);
    planner = clearbag::planners::make_planner(
        {config.planner, config.planner_model, config.planner_config});
  } catch (const clearbag::InputError& e) {
    ROS_FATAL("clearbag_vision_node: %s", e.what());
    return 2;
  }
  // The camera wait is bounded by the planning period: the loop never waits longer than one tick.
  // Lock-step (simulation): every frame, in order, as soon as it arrives; the sim node holds the
  // next frame until this one's proposals are in the control node, so none is ever superseded.
  if (config.lockstep) config.camera.max_frame_age_s = 1e9;  // never stale
  cr::RosCamera camera(nh, config.camera, config.camera_model,
                       config.lockstep ? 0.1 : 0.5 / config.rate_hz);
  // Lock-step: latched, so a control node whose subscription comes up after the first frame's
  // proposals went out still gets them (and echoes them) instead of the sim node timing out on it.
  ros::Publisher proposals_pub = nh.advertise<clearbag_msgs::GraspProposalArray>(
      config.proposals_topic, 5, /*latch=*/config.lockstep);
  ros::Publisher overlay_pub;
  if (config.publish_overlay)
    overlay_pub = nh.advertise<sensor_msgs::Image>(config.overlay_topic, 1);
  ros::Publisher markers_pub =
      nh.advertise<visualization_msgs::MarkerArray>(config.markers_topic, 1);
  // Lock-step: the sim node's frame times at full precision (image stamps are whole nanoseconds).
  std::mutex times_mutex;
  std::condition_variable time_arrived;
  std::map<ros::Time, double> frame_times;
  ros::Subscriber times_sub;
  if (config.lockstep)
    times_sub =
        nh.subscribe<std_msgs::Float64>(config.lockstep_frame_time_topic, 10,
                                        boost::function<void(const std_msgs::Float64ConstPtr&)>(
                                            [&](const std_msgs::Float64ConstPtr& m) {
                                              std::lock_guard<std::mutex> lock(times_mutex);
                                              frame_times[ros::Time(m->data)] = m->data;
                                              while (frame_times.size() > 64)
                                                frame_times.erase(frame_times.begin());
                                              time_arrived.notify_all();
                                            }));
  // The Float64 comes on its own connection and may arrive after the images: wait for it (the sim
  // node holds its clock meanwhile; its echo timeout is 10 s), and count a frame that goes out with
  // the header's whole-nanosecond stamp instead (a shift on a window boundary, docs/ros.md).
  std::uint64_t rounded_stamps = 0;
  auto exact_stamp = [&](double stamp_s) {
    std::unique_lock<std::mutex> lock(times_mutex);
    const ros::Time key(stamp_s);
    time_arrived.wait_for(lock, std::chrono::seconds(5),
                          [&] { return frame_times.count(key) > 0 || !ros::ok(); });
    const auto it = frame_times.find(key);
    if (it != frame_times.end()) return it->second;
    ++rounded_stamps;
    ROS_WARN(
        "clearbag_vision_node: lock-step: no frame time for the frame at %.9f s within 5 s; using "
        "its header stamp",
        stamp_s);
    return stamp_s;
  };
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ROS_INFO("clearbag_vision_node: planner %s at %s on %s%s", planner->name().c_str(),
           config.lockstep ? "every frame (lock-step)"
                           : (std::to_string(config.rate_hz) + " Hz").c_str(),
           config.camera.color_topic.c_str(),
           config.camera.use_depth ? (" + " + config.camera.depth_topic).c_str() : "");

  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / config.rate_hz));
  auto next = clock::now() + period;
  std::uint64_t planned = 0, plan_failures = 0, found = 0;
  std::map<std::string, std::uint64_t> no_grasp;
  double last_report_s = cr::steady_now_s();
  double last_info_wait_log_s = -1e9;
  while (ros::ok()) {
    std::optional<clearbag::RgbdFrame> frame = camera.next_frame();
    if (frame && config.lockstep) frame->stamp_s = exact_stamp(frame->stamp_s);
    if (frame) {
      const double t0 = cr::steady_now_s();
      clearbag::PlanResult result;
      try {
        result = planner->plan(*frame);
      } catch (const std::exception& e) {
        ++plan_failures;
        ROS_WARN_THROTTLE(1.0, "clearbag_vision_node: planner failed on a frame: %s", e.what());
        result = clearbag::PlanResult::none("planner_error");
      }
      if (static_cast<int>(result.proposals.size()) > config.max_proposals)
        result.proposals.resize(config.max_proposals);
      const double plan_time_s = cr::steady_now_s() - t0;
      ++planned;
      if (result.found())
        ++found;
      else
        ++no_grasp[result.no_grasp_reason];
      if (cr::steady_now_s() - last_report_s > 5.0) {
        last_report_s = cr::steady_now_s();
        std::string reasons;
        for (const auto& [reason, n] : no_grasp) reasons += " " + reason + " " + std::to_string(n);
        ROS_INFO("clearbag_vision_node: %llu frames planned, grasp in %llu;%s",
                 static_cast<unsigned long long>(planned), static_cast<unsigned long long>(found),
                 reasons.c_str());
      }
      auto msg = cr::proposals_to_message(
          result, planner->name(), frame->stamp_s, config.base_frame,
          frame->frame_id.empty() ? config.camera.color_topic : frame->frame_id);
      const cr::RosCameraStats s = camera.stats();
      msg.plan_time_s = plan_time_s;
      msg.frame_age_s = ros::Time::now().toSec() - frame->stamp_s;
      msg.frames_received = s.pairs;
      msg.frames_planned = planned;
      msg.frames_dropped_stale = s.dropped_stale;
      msg.frames_dropped_unsynced = s.unsynced();
      msg.frames_dropped_invalid = s.dropped_invalid + plan_failures;
      proposals_pub.publish(msg);
      if (markers_pub.getNumSubscribers() > 0)
        markers_pub.publish(
            cr::proposal_markers(result.proposals, config.base_frame, frame->stamp_s));
      if (config.publish_overlay && overlay_pub.getNumSubscribers() > 0) {
        char caption[160];
        std::snprintf(caption, sizeof caption, "%s  plan %.1f ms  dropped stale %llu unsynced %llu",
                      planner->name().c_str(), 1e3 * plan_time_s,
                      static_cast<unsigned long long>(s.dropped_stale),
                      static_cast<unsigned long long>(s.unsynced()));
        overlay_pub.publish(cr::image_to_message(cr::draw_overlay(*frame, result, caption),
                                                 frame->stamp_s, frame->frame_id));
      }
    } else if (config.lockstep && camera.stats().waited_for_info > 0 &&
               camera.stats().delivered == 0) {
      // On wall time: ROS_*_THROTTLE runs on ROS time, which stands still here.
      if (cr::steady_now_s() - last_info_wait_log_s > 2.0) {
        last_info_wait_log_s = cr::steady_now_s();
        ROS_INFO("clearbag_vision_node: lock-step: the first frame waits for %s",
                 config.camera.info_topic.c_str());
      }
    } else if (camera.stats().dropped_invalid > 0) {
      ROS_WARN_THROTTLE(2.0, "clearbag_vision_node: dropping invalid frames: %s",
                        camera.last_error().c_str());
    }
    if (config.lockstep) continue;  // next_frame() waits for the next frame
    std::this_thread::sleep_until(next);
    next += period;
    if (clock::now() > next) next = clock::now() + period;  // fell behind: skip, do not burst
  }
  const cr::RosCameraStats s = camera.stats();
  std::fprintf(
      stderr,
      "clearbag_vision_node: planned %llu frames; pairs %llu, superseded %llu, dropped stale %llu, "
      "unsynced %llu, invalid %llu%s\n",
      static_cast<unsigned long long>(planned), static_cast<unsigned long long>(s.pairs),
      static_cast<unsigned long long>(s.superseded),
      static_cast<unsigned long long>(s.dropped_stale),
      static_cast<unsigned long long>(s.unsynced()),
      static_cast<unsigned long long>(s.dropped_invalid),
      config.lockstep
          ? ("; lock-step: " + std::to_string(s.waited_for_info) + " held for camera_info, " +
             std::to_string(rounded_stamps) + " rounded stamps")
                .c_str()
          : "");
  spinner.stop();
  return 0;
}

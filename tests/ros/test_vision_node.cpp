// clearbag_vision_node against a real master: this test process plays the RealSense (1280x720
// colour + depth at 30 Hz) and reads the proposals.
#include <clearbag_msgs/GraspProposalArray.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#ifdef CLEARBAG_HAVE_TF2
#include <geometry_msgs/TransformStamped.h>
#include <tf2_ros/static_transform_broadcaster.h>
#endif

#include <mutex>

#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/io/rgbd_frame.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/synthetic_camera.hpp"
#include "ros_graph.hpp"

namespace cr = clearbag::ros;
namespace rt = clearbag::rostest;

namespace {

struct Got {
  double t_s;    // steady receive time
  double lag_s;  // ROS now at receipt minus the frame stamp
  clearbag_msgs::GraspProposalArray msg;
};

class FakeRealSense {
 public:
  // width x height colour with aligned depth (depth_frame: the depth's frame_id;
  // realsense2_camera's unaligned depth is in camera_depth_optical_frame).
  explicit FakeRealSense(::ros::NodeHandle& nh, int width = 1280, int height = 720,
                         const std::string& depth_frame = "camera_color_optical_frame") {
    cr::SyntheticCameraConfig c;
    c.width_px = width;
    c.height_px = height;
    const cr::SyntheticCamera cam(c);
    frame_ = cam.frame_at(0.0);
    K_ = cam.intrinsics();
    const auto& f = frame_;
    color_ = cr::image_to_message(f.color_bgr, 0.0, "camera_color_optical_frame");
    depth_ = cr::image_to_message(clearbag::depth_m_to_mm(f.depth_m), 0.0, depth_frame);
    info_ = cr::camera_info_to_message(cam.intrinsics(), 0.0, "camera_color_optical_frame");
    color_pub_ = nh.advertise<sensor_msgs::Image>("/camera/color/image_raw", 2);
    depth_pub_ = nh.advertise<sensor_msgs::Image>("/camera/aligned_depth_to_color/image_raw", 2);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("/camera/color/camera_info", 2);
    sub_ = nh.subscribe<clearbag_msgs::GraspProposalArray>(
        "/clearbag/proposals", 100,
        boost::function<void(const clearbag_msgs::GraspProposalArrayConstPtr&)>(
            [this](const clearbag_msgs::GraspProposalArrayConstPtr& m) {
              const double lag = ::ros::Time::now().toSec() - m->header.stamp.toSec();
              std::lock_guard<std::mutex> lock(mutex_);
              got_.push_back({rt::now_s(), lag, *m});
            }));
  }
  bool connected(double timeout_s) {
    return rt::wait_until(
        [&] {
          return color_pub_.getNumSubscribers() > 0 && depth_pub_.getNumSubscribers() > 0 &&
                 sub_.getNumPublishers() > 0;
        },
        timeout_s);
  }
  // One frame now; depth_skew_s shifts the depth stamp (an unsynchronised pair when large).
  void publish(double depth_skew_s = 0.0) {
    const ::ros::Time stamp = ::ros::Time::now();
    color_.header.stamp = info_.header.stamp = stamp;
    depth_.header.stamp = stamp + ::ros::Duration(depth_skew_s);
    color_pub_.publish(color_);
    depth_pub_.publish(depth_);
    info_pub_.publish(info_);
    ++published_;
  }
  std::vector<Got> got() {
    std::lock_guard<std::mutex> lock(mutex_);
    return got_;
  }
  std::size_t n_got() {
    std::lock_guard<std::mutex> lock(mutex_);
    return got_.size();
  }
  int published() const { return published_; }
  const clearbag::RgbdFrame& frame() const { return frame_; }
  const clearbag::PinholeIntrinsics& intrinsics() const { return K_; }

 private:
  clearbag::RgbdFrame frame_;
  clearbag::PinholeIntrinsics K_;
  sensor_msgs::Image color_, depth_;
  sensor_msgs::CameraInfo info_;
  ::ros::Publisher color_pub_, depth_pub_, info_pub_;
  ::ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<Got> got_;
  std::atomic<int> published_{0};
};

const std::vector<std::string> kArgs = {"_planner:=image_centre", "_rate_hz:=30",
                                        "_camera_model/model:=pinhole"};

}  // namespace

TEST(VisionNode, KeepsUpWith30HzHdColourAndDepth) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeRealSense camera(graph->nh());
  rt::Child& node = graph->start_node("clearbag_vision_node", kArgs);
  ASSERT_TRUE(camera.connected(20.0)) << node.log_tail();
  {
    rt::Ticker frames(30.0, [&] { camera.publish(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(4000));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto got = camera.got();
  ASSERT_GT(got.size(), 10u) << node.log_tail();
  // Skip the first second (connection set-up), measure the rest.
  std::vector<double> lag_ms;
  for (const auto& g : got)
    if (g.t_s > got.front().t_s + 1.0) lag_ms.push_back(1e3 * g.lag_s);
  const double span_s = got.back().t_s - got.front().t_s;
  const double rate_hz = (got.size() - 1) / span_s;
  const auto& last = got.back().msg;
  std::printf(
      "[ measured ] vision node on 1280x720 bgr8+16UC1 at 30 Hz: %zu of %d frames planned "
      "(%.1f Hz), lag frame stamp -> proposals received p50 %.1f ms, p95 %.1f ms, max %.1f ms; "
      "plan %.2f ms; dropped stale %llu, unsynced %llu, invalid %llu\n",
      got.size(), camera.published(), rate_hz, rt::percentile(lag_ms, 0.5),
      rt::percentile(lag_ms, 0.95), rt::percentile(lag_ms, 1.0), 1e3 * last.plan_time_s,
      static_cast<unsigned long long>(last.frames_dropped_stale),
      static_cast<unsigned long long>(last.frames_dropped_unsynced),
      static_cast<unsigned long long>(last.frames_dropped_invalid));
  // Keeping up: the node plans most of the frames that reach it (it is not the bottleneck; what
  // the transport delivers on a loaded machine is reported above, not asserted), on fresh frames
  // (median lag small, nothing dropped as stale), and every proposal has a pose in W.
  std::printf("[ measured ] frames reaching the node %llu, planned %llu\n",
              static_cast<unsigned long long>(last.frames_received),
              static_cast<unsigned long long>(last.frames_planned));
  EXPECT_GE(2 * last.frames_planned, last.frames_received);
  EXPECT_LT(rt::percentile(lag_ms, 0.5), 100.0);
  EXPECT_LE(20 * last.frames_dropped_stale, last.frames_received);  // <= 5 % stale
  EXPECT_EQ(last.frames_dropped_invalid, 0u);
  ASSERT_EQ(last.proposals.size(), 1u);
  EXPECT_TRUE(last.proposals[0].has_pose);
  EXPECT_NEAR(last.proposals[0].u_px, 639.5, 1e-9);
  EXPECT_EQ(last.header.frame_id, "base");
  EXPECT_EQ(node.stop(), 0) << node.log_tail();
}

TEST(VisionNode, SurvivesACameraThatStopsAndRestartsAndDropsUnsyncedPairs) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeRealSense camera(graph->nh());
  rt::Child& node = graph->start_node("clearbag_vision_node", kArgs);
  ASSERT_TRUE(camera.connected(20.0)) << node.log_tail();
  auto burst = [&](double seconds, double skew_s) {
    rt::Ticker frames(30.0, [&] { camera.publish(skew_s); });
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  };
  burst(1.0, 0.0);
  const double t_pause = ::ros::Time::now().toSec();
  ASSERT_TRUE(rt::wait_until([&] { return camera.n_got() > 0; }, 2.0)) << node.log_tail();
  const std::size_t n1 = camera.n_got();
  // The camera stops for 1.5 s: the node stays up and plans nothing newer than the pause.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_TRUE(node.running()) << node.log_tail();
  const std::size_t n2 = camera.n_got();
  for (const auto& g : camera.got()) EXPECT_LE(g.msg.header.stamp.toSec(), t_pause);
  // It restarts: proposals resume, for the new frames.
  const double t_restart = ::ros::Time::now().toSec();
  burst(1.0, 0.0);
  ASSERT_TRUE(rt::wait_until([&] { return camera.n_got() > n2 + 5; }, 2.0)) << node.log_tail();
  EXPECT_GT(camera.got().back().msg.header.stamp.toSec(), t_restart);
  // Depth stamps 5 s off the colour (a depth camera on another clock; max_skew_s 0.02): no pairs,
  // counted as unsynchronised.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::size_t n3 = camera.n_got();
  const auto unsynced_before = camera.got().back().msg.frames_dropped_unsynced;
  burst(1.0, 5.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(camera.n_got(), n3) << "unsynchronised pairs were planned";
  burst(0.5, 0.0);  // a good burst to read the counters
  ASSERT_TRUE(rt::wait_until([&] { return camera.n_got() > n3 + 3; }, 2.0));
  const auto& last = camera.got().back().msg;
  std::printf(
      "[ measured ] restart: %zu proposals before the pause, %zu after; unsynced counter %llu -> "
      "%llu\n",
      n1, camera.n_got() - n2, static_cast<unsigned long long>(unsynced_before),
      static_cast<unsigned long long>(last.frames_dropped_unsynced));
  EXPECT_GE(last.frames_dropped_unsynced, unsynced_before + 20);
  EXPECT_EQ(node.stop(), 0) << node.log_tail();
}

// A RealSense started at its default 640x480: the paper model is scaled to the image and the
// pinhole model is built from camera_info; both give the grasp in W (image_centre planner: the
// centre pixel), where the models built here from the same numbers put it.
TEST(VisionNode, A640x480CameraGivesGraspsInTheBaseFrameThroughThePaperAndThePinholeModel) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeRealSense camera(graph->nh(), 640, 480);
  auto expected = [&](std::shared_ptr<const clearbag::CameraModel> model) {
    clearbag::RgbdFrame f = camera.frame();
    f.camera_model = std::move(model);
    std::vector<clearbag::GraspProposal> p(1);
    p[0].uv_px = {319.5, 239.5};
    clearbag::map_proposals_to_world(f, p);
    return p[0].pose->p_WG;
  };
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // rpy (3, 0.2, 0.5) at (0.5, 0.1, 0.6)
  X_WC.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  X_WC.translation() = Eigen::Vector3d(0.5, 0.1, 0.6);
  struct Case {
    std::vector<std::string> args;
    Eigen::Vector3d p_W;
  };
  const std::vector<Case> cases = {
      {{"_planner:=image_centre", "_camera_model/model:=paper"},
       expected(std::make_shared<clearbag::ScaleShiftCameraModel>(
           clearbag::ScaleShiftCameraModel::paper_full_frame().resized(640, 480)))},
      {{"_planner:=image_centre", "_camera_model/model:=pinhole", "_camera_model/pose_source:=X_WC",
        "_camera_model/p_WC:=[0.5,0.1,0.6]", "_camera_model/rpy_WC:=[3.0,0.2,0.5]"},
       expected(
           std::make_shared<clearbag::PinholeCameraModel>(camera.intrinsics(), X_WC, -0.015))}};
  for (const Case& c : cases) {
    rt::Child& node = graph->start_node("clearbag_vision_node", c.args);
    ASSERT_TRUE(camera.connected(20.0)) << node.log_tail();
    const std::size_t before = camera.n_got();
    ASSERT_TRUE(rt::wait_until(
        [&] {
          camera.publish();
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          return camera.n_got() >= before + 3;
        },
        20.0))
        << node.log_tail();
    const auto last = camera.got().back().msg;
    ASSERT_EQ(last.proposals.size(), 1u) << c.args[1];
    const auto& p = last.proposals[0];
    ASSERT_TRUE(p.has_pose) << c.args[1];
    EXPECT_NEAR(p.u_px, 319.5, 1e-9);
    EXPECT_NEAR(p.p_WG.x, c.p_W.x(), 1e-6) << c.args[1];
    EXPECT_NEAR(p.p_WG.y, c.p_W.y(), 1e-6) << c.args[1];
    EXPECT_NEAR(p.p_WG.z, -0.015, 1e-9) << c.args[1];
    EXPECT_EQ(last.frames_dropped_invalid, 0u);
    EXPECT_EQ(node.stop(), 0) << node.log_tail();
  }
  // The two models differ here (different poses): the check above is not trivially true.
  EXPECT_GT((cases[0].p_W - cases[1].p_W).norm(), 0.05);
}

// camera_model/pose_source tf: X_WC comes from a TF lookup base -> the colour frame's frame_id,
// here a static transform this test process broadcasts (as static_transform_publisher would).
// Until the transform exists every frame is dropped with the reason in the log; then the grasps
// are where that pose puts them.
TEST(VisionNode, TheCameraPoseFromAStaticTransformPutsGraspsInTheBaseFrame) {
#ifndef CLEARBAG_HAVE_TF2
  GTEST_SKIP() << "built without tf2_ros (libtf2-ros-dev)";
#else
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeRealSense camera(graph->nh(), 640, 480);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // turned about its optical axis too
  X_WC.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(2.9, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  X_WC.translation() = Eigen::Vector3d(0.45, 0.2, 0.55);
  rt::Child& node = graph->start_node("clearbag_vision_node",
                                      {"_planner:=image_centre", "_camera_model/model:=pinhole",
                                       "_camera_model/pose_source:=tf", "_base_frame:=base"});
  ASSERT_TRUE(camera.connected(20.0)) << node.log_tail();
  ASSERT_TRUE(rt::wait_until(
      [&] {
        camera.publish();
        return rt::wait_until(
            [&] {
              return node.log_tail().find("no transform base -> camera_color_optical_frame") !=
                     std::string::npos;
            },
            0.05);
      },
      20.0))
      << node.log_tail();
  for (const Got& g : camera.got())
    for (const auto& p : g.msg.proposals) EXPECT_FALSE(p.has_pose) << "a pose without TF";

  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped t;
  t.header.stamp = ::ros::Time::now();
  t.header.frame_id = "base";
  t.child_frame_id = "camera_color_optical_frame";
  const Eigen::Quaterniond q(X_WC.linear());
  t.transform.translation.x = X_WC.translation().x();
  t.transform.translation.y = X_WC.translation().y();
  t.transform.translation.z = X_WC.translation().z();
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  broadcaster.sendTransform(t);
  auto with_pose = [&]() -> std::optional<clearbag_msgs::GraspProposal> {
    for (const Got& g : camera.got())
      if (g.msg.proposals.size() == 1 && g.msg.proposals[0].has_pose) return g.msg.proposals[0];
    return std::nullopt;
  };
  ASSERT_TRUE(rt::wait_until(
      [&] {
        camera.publish();
        return rt::wait_until([&] { return with_pose().has_value(); }, 0.05);
      },
      20.0))
      << node.log_tail();
  clearbag::RgbdFrame f = camera.frame();
  f.camera_model =
      std::make_shared<clearbag::PinholeCameraModel>(camera.intrinsics(), X_WC, -0.015);
  std::vector<clearbag::GraspProposal> expected(1);
  expected[0].uv_px = {319.5, 239.5};
  clearbag::map_proposals_to_world(f, expected);
  ASSERT_TRUE(expected[0].pose);
  const auto p = *with_pose();
  EXPECT_NEAR(p.u_px, 319.5, 1e-9);
  EXPECT_NEAR(p.p_WG.x, expected[0].pose->p_WG.x(), 1e-6);
  EXPECT_NEAR(p.p_WG.y, expected[0].pose->p_WG.y(), 1e-6);
  EXPECT_NEAR(p.p_WG.z, -0.015, 1e-9);
  // Not the look-at default's point: the pose came through TF.
  EXPECT_GT(std::hypot(p.p_WG.x - 0.545, p.p_WG.y - 0.086), 0.02);
  EXPECT_EQ(node.stop(), 0) << node.log_tail();
#endif
}

// Depth not registered to colour (its own optical frame, as realsense2_camera's
// /camera/depth/image_rect_raw) is refused with the pinhole model, with a message naming the fix.
TEST(VisionNode, UnalignedDepthIsRefusedWithThePinholeModelAndTheLogSaysWhy) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  FakeRealSense camera(graph->nh(), 640, 480, "camera_depth_optical_frame");
  rt::Child& node = graph->start_node("clearbag_vision_node", kArgs);
  ASSERT_TRUE(camera.connected(20.0)) << node.log_tail();
  {
    rt::Ticker frames(30.0, [&] { camera.publish(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  }
  EXPECT_TRUE(rt::wait_until(
      [&] { return node.log_tail().find("not registered to colour") != std::string::npos; }, 5.0))
      << node.log_tail();
  EXPECT_NE(node.log_tail().find("align_depth:=true"), std::string::npos) << node.log_tail();
  for (const auto& g : camera.got()) EXPECT_TRUE(g.msg.proposals.empty());
  EXPECT_EQ(node.stop(), 0) << node.log_tail();
}

// The launch files parse and resolve their nodes as roslaunch reads them (no master needed):
// `roslaunch --nodes FILE record:=true` lists every node, record.launch's rosbag recorder included.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "ros_graph.hpp"

namespace {
// stdout+stderr of a shell command and its exit status.
std::pair<int, std::string> run(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  return {status, out};
}
}  // namespace

TEST(LaunchFiles, SimAndSawyerLaunchResolveEveryNodeWithTheRecorder) {
  if (!clearbag::rostest::ros_tools_available()) GTEST_SKIP() << "roscore not installed";
  const std::string src = CLEARBAG_SOURCE_DIR;
  const std::string env = "ROS_PACKAGE_PATH=" + src + " ROS_HOME=$(mktemp -d) ";
  for (const char* file : {"sim.launch", "sawyer.launch camera:=false"}) {
    const auto [status, out] = run(env + "timeout 60 roslaunch --nodes " + src + "/launch/" + file +
                                   " record:=true planner:=border");
    EXPECT_EQ(status, 0) << file << ":\n" << out;
    for (const char* node : {"/clearbag_vision_node", "/clearbag_control_node", "/clearbag_record"})
      EXPECT_NE(out.find(node), std::string::npos) << file << " lacks " << node << ":\n" << out;
  }
}

// sawyer.launch starts the RealSense through launch/realsense.launch: colour 1280x720 and depth
// aligned to colour. A stand-in realsense2_camera package (its rs_camera.launch declares the
// driver's argument names and records their values as parameters) shows what the driver is given;
// camera_pose:=FILE switches the vision node to the pinhole model with that pose file.
TEST(LaunchFiles, SawyerLaunchStartsTheRealSenseAt1280x720WithAlignedDepth) {
  if (!clearbag::rostest::ros_tools_available()) GTEST_SKIP() << "roscore not installed";
  const std::string src = CLEARBAG_SOURCE_DIR;
  char tmpl[] = "/tmp/clearbag_rs_standin_XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  const std::string pkg = dir + "/realsense2_camera";
  std::string script =
      "mkdir -p " + pkg +
      "/launch && printf '%s' '<package format=\"2\"><name>realsense2_camera</name>"
      "<version>0.0.0</version><description>stand-in</description><maintainer "
      "email=\"a@b.c\">a</maintainer>"
      "<license>BSD</license></package>' > " +
      pkg + "/package.xml && printf '%s' '<launch>";
  for (const char* a : {"camera", "serial_no", "color_width", "color_height", "color_fps",
                        "depth_fps", "align_depth", "enable_sync"})
    script += std::string("<arg name=\"") + a + "\" default=\"-1\"/><param name=\"/rs_standin/" +
              a + "\" value=\"$(arg " + a + ")\"/>";
  script += "</launch>' > " + pkg + "/launch/rs_camera.launch";
  ASSERT_EQ(run(script).first, 0);
  const std::string env = "ROS_PACKAGE_PATH=" + src + ":" + dir + " ROS_HOME=$(mktemp -d) ";
  const auto [status, out] = run(env + "timeout 60 roslaunch --dump-params " + src +
                                 "/launch/sawyer.launch camera_pose:=/tmp/camera_pose.json");
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("/rs_standin/align_depth: true"), std::string::npos) << out;
  EXPECT_NE(out.find("/rs_standin/color_width: 1280"), std::string::npos) << out;
  EXPECT_NE(out.find("/rs_standin/color_height: 720"), std::string::npos) << out;
  EXPECT_NE(out.find("/rs_standin/camera: camera"), std::string::npos) << out;
  EXPECT_NE(out.find("/clearbag_vision_node/camera_model/pose_source: file"), std::string::npos)
      << out;
  EXPECT_NE(out.find("/clearbag_vision_node/camera_model/pose_file: /tmp/camera_pose.json"),
            std::string::npos)
      << out;
  EXPECT_NE(
      out.find(
          "/clearbag_vision_node/camera/depth_topic: /camera/aligned_depth_to_color/image_raw"),
      std::string::npos)
      << out;
  run("rm -rf " + dir);
}

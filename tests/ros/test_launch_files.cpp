// The launch files parse and resolve their nodes as roslaunch reads them (no master needed):
// `roslaunch --nodes FILE record:=true` lists every node, record.launch's rosbag recorder included.
#include <gtest/gtest.h>

#include <cstdio>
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
  for (const char* file : {"sim.launch", "sawyer.launch"}) {
    const auto [status, out] =
        run(env + "timeout 60 roslaunch --nodes " + src + "/launch/" + file + " record:=true planner:=border");
    EXPECT_EQ(status, 0) << file << ":\n" << out;
    for (const char* node : {"/clearbag_vision_node", "/clearbag_control_node", "/clearbag_record"})
      EXPECT_NE(out.find(node), std::string::npos) << file << " lacks " << node << ":\n" << out;
  }
}

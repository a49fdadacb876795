// Replaying recorded camera topics offline: BagCamera pairing and `clearbag detect --bag`.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/bag_camera.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "common/test_util.hpp"

namespace cr = clearbag::ros;
namespace fs = std::filesystem;

namespace {
// A bag of `n` synthetic 1280x720 frames at 30 Hz (stamps from t0), plus, after them, one colour
// image whose depth is 0.5 s off (unsynchronised) and one pair with a truncated colour image.
std::string write_test_bag(const std::string& name, int n) {
  const std::string path = (fs::temp_directory_path() / name).string();
  const clearbag::RgbdFrame f =
      clearbag::vision::draw_synthetic_frame(clearbag::vision::SyntheticScene{});
  auto color = cr::image_to_message(f.color_bgr, 0, "cam");
  auto depth = cr::image_to_message(clearbag::depth_m_to_mm(f.depth_m), 0, "cam");
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double t0 = 100.0;
  int k = 0;
  for (; k < n; ++k) {
    const ::ros::Time t(t0 + k / 30.0);
    color.header.stamp = t;
    depth.header.stamp = t + ::ros::Duration(0.004);  // small skew, as a real camera
    bag.write("/camera/color/image_raw", t, color);
    bag.write("/camera/aligned_depth_to_color/image_raw", t, depth);
  }
  const ::ros::Time t(t0 + (k++) / 30.0);
  color.header.stamp = t;
  depth.header.stamp = t + ::ros::Duration(0.5);
  bag.write("/camera/color/image_raw", t, color);
  bag.write("/camera/aligned_depth_to_color/image_raw", t + ::ros::Duration(0.5), depth);
  const ::ros::Time t2(t0 + 2.0);
  color.header.stamp = depth.header.stamp = t2;
  color.data.resize(100);
  bag.write("/camera/color/image_raw", t2, color);
  bag.write("/camera/aligned_depth_to_color/image_raw", t2, depth);
  bag.close();
  return path;
}

std::string run(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  *status = WEXITSTATUS(::pclose(p));
  return out;
}
}  // namespace

TEST(BagCamera, PairsColourAndDepthByStampAndCountsTheRest) {
  const std::string path = write_test_bag("clearbag_test_pairs.bag", 5);
  cr::BagCamera camera(path);
  std::vector<double> stamps;
  while (auto f = camera.next_frame()) {
    EXPECT_TRUE(f->has_depth());
    EXPECT_EQ(f->width(), 1280);
    EXPECT_GT(f->depth_m.at<float>(0, 0), 0.f);
    stamps.push_back(f->stamp_s);
  }
  ASSERT_EQ(stamps.size(), 5u);
  for (std::size_t i = 0; i < stamps.size(); ++i) EXPECT_NEAR(stamps[i], 100.0 + i / 30.0, 1e-6);
  EXPECT_EQ(camera.stats().unsynced, 1u);
  EXPECT_EQ(camera.stats().invalid, 1u);
  EXPECT_NE(camera.last_error().find("/camera/color/image_raw"), std::string::npos)
      << camera.last_error();
  fs::remove(path);
}

TEST(BagCamera, MissingFileOrTopicIsAnInputErrorNamingIt) {
  EXPECT_THROW(cr::BagCamera("/nonexistent/run.bag"), clearbag::InputError);
  const std::string path = write_test_bag("clearbag_test_topics.bag", 2);
  cr::RosCameraConfig topics;
  topics.color_topic = "/other/image";
  const std::string msg = clearbag::test::input_error([&] { cr::BagCamera camera(path, topics); });
  EXPECT_NE(msg.find("/other/image"), std::string::npos) << "'" << msg << "'";
  fs::remove(path);
}

TEST(DetectBag, CliReplaysTheBagThroughThePlannerOneJsonLinePerFrame) {
  const std::string path = write_test_bag("clearbag_test_cli.bag", 4);
  int status = -1;
  const std::string out = run(std::string(CLEARBAG_CLI) + " detect --bag " + path +
                                  " --planner classical --json 2>/dev/null",
                              &status);
  EXPECT_EQ(status, 0) << out;
  std::istringstream lines(out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_NE(line.find("\"status\":\"ok\""), std::string::npos)
        << line;  // the synthetic scene has a grasp
    ++n;
  }
  EXPECT_EQ(n, 4);
  int bad_status = -1;
  run(std::string(CLEARBAG_CLI) + " detect --bag /nonexistent.bag 2>/dev/null", &bad_status);
  EXPECT_EQ(bad_status, 2);
  fs::remove(path);
}

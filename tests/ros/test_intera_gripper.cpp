// The Intera gripper bridge: message compatibility with Rethink's intera_core_msgs, the JSON of
// the "set position_m" command, reading the device state, and RosRobot with gripper: intera.
#include <gtest/gtest.h>
#include <ros/message_traits.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/intera_gripper.hpp"
#include "clearbag/ros/ros_robot.hpp"
#include "ros_graph.hpp"

namespace cr = clearbag::ros;
namespace rt = clearbag::rostest;

namespace {
intera_core_msgs::IODataStatus signal(const std::string& name, const std::string& data) {
  intera_core_msgs::IODataStatus s;
  s.name = name;
  s.format = R"({"type":"float"})";
  s.data = data;
  return s;
}
}  // namespace

TEST(InteraGripper, IoComponentCommandMd5MatchesSawyersIntera) {
  // The MD5 Rethink's generated classes carry for intera_core_msgs/IOComponentCommand; a robot
  // drops a message whose MD5 differs.
  EXPECT_STREQ(::ros::message_traits::md5sum<intera_core_msgs::IOComponentCommand>(),
               "ede95ba2953dc221dc82cac20f697530");
  EXPECT_STREQ(::ros::message_traits::datatype<intera_core_msgs::IOComponentCommand>(),
               "intera_core_msgs/IOComponentCommand");
}

TEST(InteraGripper, IoDeviceStatusMd5MatchesSawyersIntera) {
  // The gripper state message and, through it, IOComponentStatus, IODataStatus and IOStatus.
  EXPECT_STREQ(::ros::message_traits::md5sum<intera_core_msgs::IODeviceStatus>(),
               "0d0c97a2d700848e7ad46e09a77cf896");
  EXPECT_STREQ(::ros::message_traits::md5sum<intera_core_msgs::IOStatus>(),
               "a8daeb84c9abffc88ad8ca636f5fd8a0");
}

TEST(InteraGripper, CommandSetsPositionMAsJsonWithTheStamp) {
  cr::InteraGripperConfig c;
  clearbag::GripperCommand cmd;
  cmd.opening_m = 0.0213;
  const auto msg = cr::intera_gripper_command(cmd, 12.5, c);
  ASSERT_TRUE(msg);
  EXPECT_EQ(msg->op, "set");
  EXPECT_DOUBLE_EQ(msg->time.toSec(), 12.5);
  const auto args = nlohmann::json::parse(msg->args);
  const auto& pos = args.at("signals").at("position_m");
  EXPECT_EQ(pos.at("format").at("type"), "float");
  ASSERT_EQ(pos.at("data").size(), 1u);
  EXPECT_DOUBLE_EQ(pos.at("data")[0].get<double>(), 0.0213);
  // and the force limit, nothing else
  EXPECT_EQ(args.at("signals").size(), 2u);
  EXPECT_DOUBLE_EQ(args.at("signals").at("holding_force_n").at("data")[0].get<double>(),
                   cmd.max_force_n);
}

TEST(InteraGripper, CommandClampsToTheGrippersRangeAndNeverSendsNan) {
  cr::InteraGripperConfig c;
  auto position = [&](double opening) -> std::optional<double> {
    clearbag::GripperCommand cmd;
    cmd.opening_m = opening;
    const auto msg = cr::intera_gripper_command(cmd, 1.0, c);
    if (!msg) return std::nullopt;
    return nlohmann::json::parse(msg->args)["signals"]["position_m"]["data"][0].get<double>();
  };
  EXPECT_DOUBLE_EQ(*position(0.042), c.max_position_m);  // clearbag's open is 0.042 m
  EXPECT_DOUBLE_EQ(*position(-0.01), c.min_position_m);
  EXPECT_DOUBLE_EQ(*position(0.0), 0.0);
  EXPECT_FALSE(position(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(position(std::numeric_limits<double>::infinity()));
}

TEST(InteraGripper, ReadingTakesPositionAndForceResponsesAndRejectsMalformedData) {
  intera_core_msgs::IODeviceStatus st;
  st.device.status.tag = intera_core_msgs::IOStatus::READY;
  st.signals = {signal("is_moving", "[false]"), signal("position_response_m", "[0.0315]"),
                signal("force_response_n", "[4.5]")};
  auto r = cr::intera_gripper_reading(st);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ready);
  EXPECT_DOUBLE_EQ(*r->opening_m, 0.0315);
  EXPECT_DOUBLE_EQ(*r->force_n, 4.5);

  st.signals = {signal("force_response_n", "[1.0]")};
  st.device.status.tag = intera_core_msgs::IOStatus::BUSY;
  r = cr::intera_gripper_reading(st);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ready);
  EXPECT_FALSE(r->opening_m);  // absent, not invented

  for (const std::string bad : {"", "[", "[]", "[\"x\"]", "0.03", "[NaN]", "{\"a\":1}"}) {
    st.signals = {signal("position_response_m", bad)};
    EXPECT_FALSE(cr::intera_gripper_reading(st)) << "data: " << bad;
  }
}

TEST(InteraGripper, ConfigRejectsAnUnknownGripperAndABadRange) {
  cr::RosRobotConfig c;
  c.gripper = "robotiq";
  EXPECT_THROW(c.validate(), clearbag::ConfigError);
  c.gripper = "intera";
  EXPECT_NO_THROW(c.validate());
  c.intera_gripper.max_position_m = -1.0;
  EXPECT_THROW(c.validate(), clearbag::ConfigError);
}

TEST(InteraGripper, RosRobotSendsIoCommandsAndReadsTheDeviceStateOverRos) {
  if (!rt::ros_tools_available()) GTEST_SKIP() << "roscore not installed";
  rt::RosGraph* g = rt::RosGraph::get();
  ASSERT_NE(g, nullptr);
  cr::RosRobotConfig config;
  config.gripper = "intera";
  config.realtime_priority = 0;
  config.intera_gripper.command_topic = "/test_intera/command";
  config.intera_gripper.state_topic = "/test_intera/state";
  config.joint_state_topic = "/test_intera/joint_states";
  config.command_topic = "/test_intera/joint_command";
  std::mutex mutex;
  std::vector<intera_core_msgs::IOComponentCommand> received;
  auto sub = g->nh().subscribe<intera_core_msgs::IOComponentCommand>(
      config.intera_gripper.command_topic, 10,
      boost::function<void(const intera_core_msgs::IOComponentCommandConstPtr&)>(
          [&](const intera_core_msgs::IOComponentCommandConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            received.push_back(*m);
          }));
  auto state_pub =
      g->nh().advertise<intera_core_msgs::IODeviceStatus>(config.intera_gripper.state_topic, 10);
  auto js_pub = g->nh().advertise<sensor_msgs::JointState>(config.joint_state_topic, 10);
  cr::RosRobot robot(g->nh(), config, clearbag::sawyer_description());
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return sub.getNumPublishers() > 0 && state_pub.getNumSubscribers() > 0 &&
               js_pub.getNumSubscribers() > 0;
      },
      10.0));
  clearbag::GripperCommand close;
  close.opening_m = 0.0;
  robot.command_gripper(close);
  ASSERT_TRUE(rt::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(mutex);
        return !received.empty();
      },
      5.0));
  {
    std::lock_guard<std::mutex> l(mutex);
    EXPECT_EQ(received[0].op, "set");
    EXPECT_DOUBLE_EQ(
        nlohmann::json::parse(received[0].args)["signals"]["position_m"]["data"][0].get<double>(),
        0.0);
  }
  clearbag::JointState s;
  s.q_rad = clearbag::sawyer_description().q_neutral;
  intera_core_msgs::IODeviceStatus st;
  st.signals = {signal("position_response_m", "[0.0123]"), signal("force_response_n", "[7.0]")};
  ASSERT_TRUE(rt::wait_until(
      [&] {
        s.stamp_s = ::ros::Time::now().toSec();
        js_pub.publish(cr::joint_state_to_message(s));
        state_pub.publish(st);
        return robot.has_state() && std::abs(robot.read_state().gripper_opening_m - 0.0123) < 1e-12;
      },
      5.0));
  EXPECT_DOUBLE_EQ(robot.read_state().gripper_force_n, 7.0);
  robot.shutdown();
}

TEST(InteraGripper, SendsTheForceLimitClampedToTheGrippersRange) {
  cr::InteraGripperConfig c;
  clearbag::GripperCommand cmd;
  cmd.opening_m = 0.0;
  for (const auto& [force, sent] :
       std::vector<std::pair<double, double>>{{4.0, 4.0}, {25.0, 10.0}, {-1.0, 0.0}}) {
    cmd.max_force_n = force;
    const auto msg = cr::intera_gripper_command(cmd, 1.0, c);
    ASSERT_TRUE(msg);
    EXPECT_DOUBLE_EQ(
        nlohmann::json::parse(msg->args)["signals"]["holding_force_n"]["data"][0].get<double>(),
        sent);
  }
}

TEST(InteraGripper, ClickSmartClosesWithItsGripSignal) {
  cr::InteraGripperConfig c;
  c.device = "clicksmart";
  c.grip_signal = "grip";
  clearbag::GripperCommand cmd;
  for (const auto& [opening, grip] :
       std::vector<std::pair<double, bool>>{{0.0, true}, {0.042, false}}) {
    cmd.opening_m = opening;
    const auto msg = cr::intera_gripper_command(cmd, 1.0, c);
    ASSERT_TRUE(msg);
    const auto args = nlohmann::json::parse(msg->args);
    EXPECT_EQ(args["signals"].size(), 1u);
    EXPECT_EQ(args["signals"]["grip"]["format"]["type"], "bool");
    EXPECT_EQ(args["signals"]["grip"]["data"][0].get<bool>(), grip);
  }
}

TEST(InteraGripper, ReadyMeansCalibratedWithoutErrorAndNotMovingAsIntera) {
  auto flag = [](const std::string& name, bool v) {
    intera_core_msgs::IODataStatus s;
    s.name = name;
    s.format = R"({"type":"bool"})";
    s.data = v ? "[true]" : "[false]";
    return s;
  };
  intera_core_msgs::IODeviceStatus st;
  st.device.status.tag = intera_core_msgs::IOStatus::READY;
  st.signals = {flag("is_calibrated", false), flag("has_error", false), flag("is_moving", false)};
  auto r = cr::intera_gripper_reading(st);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ready) << "an uncalibrated gripper is not ready";
  EXPECT_FALSE(*r->is_calibrated);
  st.signals[0] = flag("is_calibrated", true);
  EXPECT_TRUE(cr::intera_gripper_reading(st)->ready);
  st.signals[2] = flag("is_moving", true);
  EXPECT_FALSE(cr::intera_gripper_reading(st)->ready);
  st.signals[2] = flag("is_moving", false);
  st.signals[1] = flag("has_error", true);
  EXPECT_FALSE(cr::intera_gripper_reading(st)->ready);
  const auto cal = cr::intera_gripper_calibrate_command(2.0);
  EXPECT_EQ(cal.op, "set");
  EXPECT_TRUE(nlohmann::json::parse(cal.args)["signals"]["calibrate"]["data"][0].get<bool>());
}

// Generated ROS message types: wire compatibility with Sawyer and the conversions to clearbag
// types.
#include <gtest/gtest.h>
#include <intera_core_msgs/CollisionDetectionState.h>
#include <intera_core_msgs/IOComponentCommand.h>
#include <intera_core_msgs/IOComponentStatus.h>
#include <intera_core_msgs/IODataStatus.h>
#include <intera_core_msgs/IODeviceStatus.h>
#include <intera_core_msgs/IOStatus.h>
#include <intera_core_msgs/RobotAssemblyState.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cmath>
#include <limits>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "common/test_util.hpp"

namespace cr = clearbag::ros;
using clearbag::JointVector;

TEST(RosMessages, JointCommandMd5MatchesSawyersIntera) {
  // Rethink's intera_core_msgs/JointCommand: a real Sawyer drops messages whose MD5 differs.
  EXPECT_STREQ(::ros::message_traits::md5sum<intera_core_msgs::JointCommand>(),
               "c8c85922d297da6209a089a906207e5d");
  EXPECT_STREQ(::ros::message_traits::datatype<intera_core_msgs::JointCommand>(),
               "intera_core_msgs/JointCommand");
  EXPECT_EQ(intera_core_msgs::JointCommand::VELOCITY_MODE, 2);
  EXPECT_EQ(intera_core_msgs::JointCommand::POSITION_MODE, 1);
}

// The MD5 of every intera_core_msgs message clearbag sends or reads, against the sums genmsg
// computes from RethinkRobotics/intera_common (tags v5.3.0 and v5.5.2 agree on every one of these,
// intera_core_msgs/msg). A subscriber
// whose MD5 differs from the robot's publisher never connects: a wrong field, type, constant or
// nested message here means the node silently never hears the robot.
TEST(RosMessages, EveryInteraMessageMd5MatchesRethinksDefinition) {
  namespace mt = ::ros::message_traits;
  namespace im = intera_core_msgs;
  EXPECT_STREQ(mt::md5sum<im::CollisionDetectionState>(), "7bde38c182b4d08fdc0635b116f65d04");
  EXPECT_STREQ(mt::md5sum<im::RobotAssemblyState>(), "df79ce5f75a6b23626e9fcdf1cc4d298");
  EXPECT_STREQ(mt::md5sum<im::JointCommand>(), "c8c85922d297da6209a089a906207e5d");
  EXPECT_STREQ(mt::md5sum<im::IODeviceStatus>(), "0d0c97a2d700848e7ad46e09a77cf896");
  EXPECT_STREQ(mt::md5sum<im::IOComponentCommand>(), "ede95ba2953dc221dc82cac20f697530");
  EXPECT_STREQ(mt::md5sum<im::IOComponentStatus>(), "7daed407477edd76573df598b0375a48");
  EXPECT_STREQ(mt::md5sum<im::IODataStatus>(), "bb31283c6afc4ddea2f5f157264e5909");
  EXPECT_STREQ(mt::md5sum<im::IOStatus>(), "a8daeb84c9abffc88ad8ca636f5fd8a0");
  EXPECT_STREQ(mt::datatype<im::CollisionDetectionState>(),
               "intera_core_msgs/CollisionDetectionState");
  EXPECT_STREQ(mt::datatype<im::RobotAssemblyState>(), "intera_core_msgs/RobotAssemblyState");
}

TEST(RosMessages, RobotAssemblyStateConstantsAreIntera) {
  using S = intera_core_msgs::RobotAssemblyState;
  EXPECT_EQ(S::ESTOP_BUTTON_UNPRESSED, 0);
  EXPECT_EQ(S::ESTOP_BUTTON_PRESSED, 1);
  EXPECT_EQ(S::ESTOP_BUTTON_UNKNOWN, 2);
  EXPECT_EQ(S::ESTOP_BUTTON_RELEASED, 3);
  EXPECT_EQ(S::ESTOP_SOURCE_NONE, 0);
  EXPECT_EQ(S::ESTOP_SOURCE_USER, 1);
  EXPECT_EQ(S::ESTOP_SOURCE_UNKNOWN, 2);
  EXPECT_EQ(S::ESTOP_SOURCE_FAULT, 3);
  EXPECT_EQ(S::ESTOP_SOURCE_ENGINE, 4);
}

TEST(RosMessages, CollisionDetectionStateIsAHeaderAndOneBool) {
  // header (4 seq + 8 stamp + 4 empty frame_id) then collision_state as one byte.
  intera_core_msgs::CollisionDetectionState msg;
  msg.collision_state = true;
  std::vector<uint8_t> buf(::ros::serialization::serializationLength(msg));
  ::ros::serialization::OStream out(buf.data(), buf.size());
  ::ros::serialization::serialize(out, msg);
  ASSERT_EQ(buf.size(), 17u);
  EXPECT_EQ(buf[16], 1u);
}

TEST(RosMessages, JointCommandSerialisesFieldsInSawyersOrder) {
  // header (seq, stamp, frame_id), int32 mode, string[] names, then four float64[] arrays.
  intera_core_msgs::JointCommand msg;
  msg.header.seq = 7;
  msg.mode = 2;
  msg.names = {"a"};
  msg.velocity = {0.5};
  std::vector<uint8_t> buf(::ros::serialization::serializationLength(msg));
  ::ros::serialization::OStream out(buf.data(), buf.size());
  ::ros::serialization::serialize(out, msg);
  // header: 4 seq + 8 stamp + 4 (empty frame_id length) = 16; mode at 16; names count at 20.
  ASSERT_EQ(buf.size(), 16u + 4 + (4 + 4 + 1) + 4 + (4 + 8) + 4 + 4);
  int32_t mode;
  std::memcpy(&mode, buf.data() + 16, 4);
  EXPECT_EQ(mode, 2);
  uint32_t n_names, n_position, n_velocity;
  std::memcpy(&n_names, buf.data() + 20, 4);
  std::memcpy(&n_position, buf.data() + 29, 4);
  std::memcpy(&n_velocity, buf.data() + 33, 4);
  EXPECT_EQ(n_names, 1u);
  EXPECT_EQ(n_position, 0u);  // position comes before velocity
  EXPECT_EQ(n_velocity, 1u);
  double v;
  std::memcpy(&v, buf.data() + 37, 8);
  EXPECT_EQ(v, 0.5);
}

TEST(RosConversions, VelocityCommandRoundTripsByName) {
  JointVector qdot;
  qdot << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  auto msg = cr::velocity_command_message(qdot, 12.5);
  EXPECT_EQ(msg.mode, intera_core_msgs::JointCommand::VELOCITY_MODE);
  ASSERT_EQ(msg.names.size(), 7u);
  EXPECT_EQ(msg.names[0], "right_j0");
  EXPECT_TRUE(msg.position.empty());
  std::swap(msg.names[0], msg.names[6]);
  std::swap(msg.velocity[0], msg.velocity[6]);
  auto back = cr::velocity_from_command(msg);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, qdot);
  msg.velocity[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(cr::velocity_from_command(msg));
}

TEST(RosConversions, JointStateIsReadByNameIgnoringHeadPan) {
  sensor_msgs::JointState msg;
  msg.name = {"head_pan", "right_j6", "right_j5", "right_j4",
              "right_j3", "right_j2", "right_j1", "right_j0"};
  msg.position = {9, 6, 5, 4, 3, 2, 1, 0};
  msg.velocity = {9, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0};
  cr::JointStateError err;
  auto s = cr::joint_state_from_message(msg, &err);
  ASSERT_TRUE(s);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(s->q_rad[j], j);
    EXPECT_DOUBLE_EQ(s->qdot_rad_s[j], 0.1 * j);
  }
}

TEST(RosConversions, JointStateWithNanMissingJointOrShortArraysIsRejected) {
  sensor_msgs::JointState good = cr::joint_state_to_message(clearbag::JointState{});
  cr::JointStateError err;
  ASSERT_TRUE(cr::joint_state_from_message(good, &err));
  auto nan = good;
  nan.position[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(cr::joint_state_from_message(nan, &err));
  EXPECT_EQ(err, cr::JointStateError::kNonFinite);
  auto inf_vel = good;
  inf_vel.velocity[4] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(cr::joint_state_from_message(inf_vel, &err));
  EXPECT_EQ(err, cr::JointStateError::kNonFinite);
  auto missing = good;
  missing.name[3] = "right_j33";
  EXPECT_FALSE(cr::joint_state_from_message(missing, &err));
  EXPECT_EQ(err, cr::JointStateError::kMissingJoint);
  auto short_pos = good;
  short_pos.position.pop_back();
  EXPECT_FALSE(cr::joint_state_from_message(short_pos, &err));
  EXPECT_EQ(err, cr::JointStateError::kSizeMismatch);
}

TEST(RosConversions, DepthMillimetresBecomeMetresAndColourConvertsToBgr) {
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  cv::Mat depth_mm(4, 6, CV_16UC1, cv::Scalar(1500));
  depth_mm.at<uint16_t>(1, 2) = 0;
  auto cmsg = cr::image_to_message(color, 3.25, "cam");
  auto dmsg = cr::image_to_message(depth_mm, 3.25, "cam");
  EXPECT_EQ(cmsg.encoding, "bgr8");
  EXPECT_EQ(dmsg.encoding, "16UC1");
  auto f = cr::frame_from_messages(cmsg, &dmsg, nullptr, "/camera");
  EXPECT_DOUBLE_EQ(f.stamp_s, 3.25);
  EXPECT_EQ(f.depth_m.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(f.depth_m.at<float>(0, 0), 1.5f);
  EXPECT_EQ(f.depth_m.at<float>(1, 2), 0.f);
  EXPECT_EQ(f.color_bgr.at<cv::Vec3b>(3, 5), cv::Vec3b(10, 20, 30));
  // rgb8: the channels are swapped into BGR.
  auto rgb = cmsg;
  rgb.encoding = "rgb8";
  auto f2 = cr::frame_from_messages(rgb, nullptr, nullptr, "/camera");
  EXPECT_EQ(f2.color_bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
}

TEST(RosConversions, BadImagesNameTheTopic) {
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  auto cmsg = cr::image_to_message(color, 1.0, "cam");
  auto truncated = cmsg;
  truncated.data.resize(10);
  const std::string msg = clearbag::test::input_error(
      [&] { cr::frame_from_messages(truncated, nullptr, nullptr, "/camera/color/image_raw"); });
  EXPECT_NE(msg.find("/camera/color/image_raw"), std::string::npos) << "'" << msg << "'";
  auto yuv = cmsg;
  yuv.encoding = "yuv422";
  EXPECT_THROW(cr::frame_from_messages(yuv, nullptr, nullptr, "/c"), clearbag::InputError);
  cv::Mat small_depth(2, 3, CV_16UC1, cv::Scalar(1000));
  auto dmsg = cr::image_to_message(small_depth, 1.0, "cam");
  EXPECT_THROW(cr::frame_from_messages(cmsg, &dmsg, nullptr, "/c"), clearbag::InputError);
  cv::Mat float_depth(4, 6, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  auto fmsg = cr::image_to_message(float_depth, 1.0, "cam");
  auto f = cr::frame_from_messages(cmsg, &fmsg, nullptr, "/c");  // NaN depth = no reading
  EXPECT_EQ(f.depth_m.at<float>(0, 0), 0.f);
}

// Found by fuzzing: a 32FC1 depth of FLT_MAX metres passed through as a reading. Past the 16-bit
// millimetre form's 65.535 m no sensor reads: such a value, like a negative one, is no reading.
TEST(RosConversions, FloatDepthPastAnySensorsRangeIsNoReading) {
  cv::Mat d(2, 4, CV_32FC1, cv::Scalar(0.75f));
  d.at<float>(0, 0) = std::numeric_limits<float>::max();
  d.at<float>(0, 1) = 1e30f;
  d.at<float>(0, 2) = 65.6f;
  d.at<float>(0, 3) = -0.5f;
  d.at<float>(1, 0) = 65.535f;
  d.at<float>(1, 1) = -std::numeric_limits<float>::infinity();
  const cv::Mat m = cr::depth_from_message(cr::image_to_message(d, 1.0, "cam"), "/depth");
  for (int c = 0; c < 4; ++c) EXPECT_EQ(m.at<float>(0, c), 0.f) << "column " << c;
  EXPECT_EQ(m.at<float>(1, 0), 65.535f) << "the 16-bit form's largest reading stays";
  EXPECT_EQ(m.at<float>(1, 1), 0.f);
  EXPECT_EQ(m.at<float>(1, 2), 0.75f);
  EXPECT_TRUE(cv::checkRange(m));
}

TEST(RosConversions, CameraInfoGivesIntrinsicsAndMustMatchTheImage) {
  clearbag::PinholeIntrinsics K{600, 610, 3.0, 2.0, 6, 4};
  auto info = cr::camera_info_to_message(K, 1.0, "cam");
  auto back = cr::intrinsics_from_message(info, "/info");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->fx, 600);
  EXPECT_EQ(back->fy, 610);
  EXPECT_EQ(back->cx, 3.0);
  EXPECT_EQ(back->width, 6);
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  auto cmsg = cr::image_to_message(color, 1.0, "cam");
  EXPECT_TRUE(cr::frame_from_messages(cmsg, nullptr, &info, "/c").intrinsics);
  info.width = 640;
  EXPECT_THROW(cr::frame_from_messages(cmsg, nullptr, &info, "/c"), clearbag::InputError);
  sensor_msgs::CameraInfo uncalibrated;
  EXPECT_FALSE(cr::intrinsics_from_message(uncalibrated, "/info"));
}

TEST(RosConversions, CameraInfoDistortionIsReadAndAnUnknownModelIsRefused) {
  clearbag::PinholeIntrinsics K{600, 610, 3.0, 2.0, 6, 4, {0.1, -0.2, 0.001, 0.002, 0.05}};
  auto info = cr::camera_info_to_message(K, 1.0, "camera_color_optical_frame");
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  const auto back = cr::intrinsics_from_message(info, "/info");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->distortion, K.distortion);
  info.distortion_model = "equidistant";
  const std::string msg =
      clearbag::test::input_error([&] { cr::intrinsics_from_message(info, "/info"); });
  EXPECT_NE(msg.find("equidistant"), std::string::npos) << msg;
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0, 0, 0, 0};  // zeros of any length: a rectified image
  EXPECT_TRUE(cr::intrinsics_from_message(info, "/info"));
}

TEST(RosConversions, DepthInAnotherFrameIsRefusedOnlyWhenItMustBeRegistered) {
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(900));
  const auto cmsg = cr::image_to_message(color, 1.0, "camera_color_optical_frame");
  const auto aligned = cr::image_to_message(depth, 1.0, "camera_color_optical_frame");
  const auto raw = cr::image_to_message(depth, 1.0, "camera_depth_optical_frame");
  EXPECT_EQ(cr::frame_from_messages(cmsg, &aligned, nullptr, "/c", true).frame_id,
            "camera_color_optical_frame");
  EXPECT_NO_THROW(cr::frame_from_messages(cmsg, &raw, nullptr, "/c", false));
  const std::string msg = clearbag::test::input_error(
      [&] { cr::frame_from_messages(cmsg, &raw, nullptr, "/c", true); });
  EXPECT_NE(msg.find("not registered to colour"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/camera/aligned_depth_to_color/image_raw"), std::string::npos) << msg;
}

TEST(RosConversions, ProposalsRoundTripAndNonFiniteOnesAreDropped) {
  clearbag::PlanResult r;
  clearbag::GraspProposal a;
  a.uv_px = {10, 20};
  a.theta_image_rad = 0.3;
  a.score = 0.9;
  a.pose = clearbag::GraspPose{{0.5, 0.1, -0.01}, 1.2};
  clearbag::GraspProposal b = a;
  b.score.reset();
  b.pose.reset();
  r.proposals = {a, b};
  auto msg = cr::proposals_to_message(r, "classical", 4.0, "base", "camera_color_optical_frame");
  ASSERT_EQ(msg.proposals.size(), 2u);
  EXPECT_EQ(msg.planner, "classical");
  EXPECT_EQ(msg.header.frame_id, "base");
  msg.proposals.push_back(msg.proposals[0]);
  msg.proposals.back().p_WG.y = std::numeric_limits<double>::quiet_NaN();
  msg.proposals.push_back(msg.proposals[0]);
  msg.proposals.back().theta_rad = 3.5;  // outside [0, pi): wrapped
  std::size_t rejected = 0;
  auto back = cr::proposals_from_message(msg, &rejected);
  EXPECT_EQ(rejected, 1u);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].uv_px, a.uv_px);
  EXPECT_EQ(*back[0].score, 0.9);
  EXPECT_EQ(back[0].pose->p_WG, a.pose->p_WG);
  EXPECT_DOUBLE_EQ(back[0].stamp_s, 4.0);
  EXPECT_FALSE(back[1].score);
  EXPECT_FALSE(back[1].pose);
  EXPECT_NEAR(back[2].pose->theta_rad, 3.5 - M_PI, 1e-12);
}

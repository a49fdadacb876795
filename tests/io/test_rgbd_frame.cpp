#include <gtest/gtest.h>

#include <cmath>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/rgbd_frame.hpp"
#include "common/test_util.hpp"

using namespace clearbag;

namespace {
RgbdFrame good_frame() {
  RgbdFrame f;
  f.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(40, 120, 60));
  f.depth_m = cv::Mat(36, 64, CV_32FC1, cv::Scalar(0.0f));
  f.depth_m.at<float>(3, 4) = 0.45f;
  return f;
}

std::string message_of(const RgbdFrame& f) {
  return clearbag::test::input_error([&] { validate_frame(f, "cam0"); });
}
}  // namespace

TEST(ValidateFrame, AcceptsAFrameWithMissingDepthReadings) {
  EXPECT_EQ(message_of(good_frame()), "");
  RgbdFrame no_depth = good_frame();
  no_depth.depth_m.release();
  EXPECT_EQ(message_of(no_depth), "");
}

TEST(ValidateFrame, NamesThePixelOfANanOrNegativeDepth) {
  RgbdFrame f = good_frame();
  f.depth_m.at<float>(7, 11) = std::nanf("");
  const std::string m = message_of(f);
  EXPECT_NE(m.find("cam0"), std::string::npos) << m;
  EXPECT_NE(m.find("u=11, v=7"), std::string::npos) << m;
  f = good_frame();
  f.depth_m.at<float>(0, 63) = -0.1f;
  EXPECT_NE(message_of(f).find("u=63, v=0"), std::string::npos);
  f = good_frame();
  f.depth_m.at<float>(1, 1) = INFINITY;
  EXPECT_NE(message_of(f), "");
}

TEST(ValidateFrame, RejectsEmptyWrongTypeAndMismatchedSizes) {
  RgbdFrame f = good_frame();
  f.color_bgr.release();
  EXPECT_NE(message_of(f).find("empty"), std::string::npos);
  f = good_frame();
  f.color_bgr = cv::Mat(36, 64, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(message_of(f).find("3-channel"), std::string::npos);
  f = good_frame();
  f.depth_m = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.0f));
  EXPECT_NE(message_of(f).find("10x10"), std::string::npos);
  f = good_frame();
  f.depth_m = cv::Mat(36, 64, CV_16UC1, cv::Scalar(0));
  EXPECT_NE(message_of(f).find("CV_32FC1"), std::string::npos);
}

TEST(DepthConversion, MillimetresToMetresAndBackKeepsZeroAsNoReading) {
  cv::Mat mm(2, 2, CV_16UC1, cv::Scalar(0));
  mm.at<std::uint16_t>(0, 1) = 431;
  const cv::Mat m = depth_mm_to_m(mm);
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), 0.431f);
  EXPECT_EQ(m.at<float>(0, 0), 0.0f);
  cv::Mat with_nan = m.clone();
  with_nan.at<float>(1, 1) = std::nanf("");
  const cv::Mat back = depth_m_to_mm(with_nan);
  EXPECT_EQ(back.at<std::uint16_t>(0, 1), 431);
  EXPECT_EQ(back.at<std::uint16_t>(1, 1), 0);
}

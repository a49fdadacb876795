// The data set (paper npy format) as the learn module reads it, and preprocessing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/npy.hpp"
#include "clearbag/learn/preprocess.hpp"
#include "clearbag/learn/trainer.hpp"
#include "common/test_util.hpp"
#include "synthetic.hpp"

using namespace clearbag;
using namespace clearbag::learn;
namespace fs = std::filesystem;
using test::input_error;

TEST(LearnDataset, NpyRoundTripThroughSessionsKeepsFramesAndLabels) {
  const auto d = test::temp_dir("learn_data_rt");
  const auto set = synth::synthetic_set(5, 3);
  write_session(d.string(), synth::to_session(set, 4));
  const auto back = make_labelled_set(read_sessions(d.string()));
  ASSERT_EQ(back.frames.size(), 5u);
  EXPECT_EQ(back.sessions, std::vector<int>{4});
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(cv::norm(back.frames[i].color_bgr, set.frames[i].color_bgr, cv::NORM_INF), 0.0);
    // Depth goes through millimetres: 0.62 m survives exactly, missing stays missing.
    EXPECT_LT(cv::norm(back.frames[i].depth_m, set.frames[i].depth_m, cv::NORM_INF), 1e-6);
    EXPECT_DOUBLE_EQ(back.labels[i].u_px, set.labels[i].u_px);
    EXPECT_DOUBLE_EQ(back.labels[i].theta_deg, set.labels[i].theta_deg);
  }
}

TEST(LearnDataset, BadFilesAreInputErrorsNamingTheFile) {
  const auto d = test::temp_dir("learn_data_bad");
  write_session(d.string(), synth::to_session(synth::synthetic_set(3, 1), 0));
  const std::string rgb = (d / "rgb_frames_0.npy").string(),
                    lab = (d / "grasp_targets_0.npy").string();
  // Truncated colour file.
  fs::resize_file(rgb, fs::file_size(rgb) - 10);
  auto msg = input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find(rgb), std::string::npos) << msg;
  // Wrong dtype: labels as float32.
  write_session(d.string(), synth::to_session(synth::synthetic_set(3, 1), 0));
  npy::write(lab, npy::Array{npy::DType::kFloat32, {3, 3}, std::vector<std::uint8_t>(36)});
  msg = input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find(lab), std::string::npos) << msg;
  // Wrong shape: 2 columns.
  npy::write(lab, npy::Array{npy::DType::kFloat64, {3, 2}, std::vector<std::uint8_t>(48)});
  msg = input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find(lab), std::string::npos) << msg;
  // NaN label.
  npy::Array nan_labels{npy::DType::kFloat64, {3, 3}, std::vector<std::uint8_t>(72)};
  nan_labels.data<double>()[4] = std::nan("");
  npy::write(lab, nan_labels);
  msg = input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  // Empty session (0 frames).
  npy::write(rgb, npy::Array{npy::DType::kUint8, {0, 36, 64, 3}, {}});
  msg = input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
  // A session without labels cannot be trained on.
  write_session(d.string(), synth::to_session(synth::synthetic_set(2, 1), 1));
  fs::remove(d / "grasp_targets_1.npy");
  const Session unlabelled = read_session(d.string(), 1, false);
  msg = input_error([&] { make_labelled_set({unlabelled}); });
  EXPECT_NE(msg.find("grasp_targets_1.npy"), std::string::npos) << msg;
}

TEST(LearnDataset, RealFramesAreDataFramesWithLabels) {
  const std::string dir = CLEARBAG_REAL_DATA_DIR;
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not present";
  const auto set = make_labelled_set(read_sessions(dir, {0}));
  ASSERT_GT(set.frames.size(), 0u);
  EXPECT_EQ(set.frames[0].color_bgr.cols, kNetWidth);
  EXPECT_EQ(set.frames[0].color_bgr.rows, kNetHeight);
  for (const auto& l : set.labels) {
    EXPECT_GE(l.theta_deg, 0.0);
    EXPECT_LT(l.theta_deg, 180.0);
  }
}

TEST(Preprocess, FullFramePixelLandsInTheCentreQuarterCell) {
  // A 10x10 bright block covering network pixel (20, 7) of a 1280x720 frame's centre quarter
  // (columns 320..959, rows 180..539; 10 frame pixels per network pixel).
  RgbdFrame f;
  f.color_bgr = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  f.depth_m = cv::Mat(720, 1280, CV_32FC1, cv::Scalar(0.f));
  f.color_bgr(cv::Rect(320 + 200, 180 + 70, 10, 10)).setTo(cv::Scalar(10, 20, 250));
  f.depth_m(cv::Rect(320 + 200, 180 + 70, 10, 10)).setTo(0.5f);
  f.depth_m(cv::Rect(320 + 300, 180 + 100, 4, 10)).setTo(0.7f);  // 40 % valid: no reading
  f.depth_m(cv::Rect(0, 0, 10, 10)).setTo(0.9f);                 // outside the crop
  const NetFrame n = to_net_frame(f);
  ASSERT_EQ(n.color_bgr.size(), cv::Size(64, 36));
  double maxv;
  cv::Point at;
  std::vector<cv::Mat> ch;
  cv::split(n.color_bgr, ch);
  cv::minMaxLoc(ch[2], nullptr, &maxv, nullptr, &at);
  EXPECT_EQ(at, cv::Point(20, 7));
  EXPECT_EQ(maxv, 250);
  EXPECT_EQ(cv::countNonZero(ch[2]), 1);
  EXPECT_FLOAT_EQ(n.depth_m.at<float>(7, 20), 0.5f);
  EXPECT_EQ(n.depth_m.at<float>(10, 30), 0.f);
  EXPECT_EQ(cv::countNonZero(n.depth_m), 1);
  // The map sends the network pixel back to the block's centre and forth again.
  const Eigen::Vector2d uv = n.map.to_source({20, 7});
  EXPECT_DOUBLE_EQ(uv.x(), 524.5);
  EXPECT_DOUBLE_EQ(uv.y(), 254.5);
  EXPECT_LT((n.map.to_net(uv) - Eigen::Vector2d(20, 7)).norm(), 1e-12);
}

TEST(Preprocess, DataFramesAreUsedAsTheyAreAndOddSizesRejected) {
  const auto set = synth::synthetic_set(1, 5);
  RgbdFrame f;
  f.color_bgr = set.frames[0].color_bgr;
  f.depth_m = set.frames[0].depth_m;
  const NetFrame n = to_net_frame(f);
  EXPECT_EQ(cv::norm(n.color_bgr, f.color_bgr, cv::NORM_INF), 0.0);
  EXPECT_DOUBLE_EQ(n.map.to_source({3, 4}).x(), 3.0);
  RgbdFrame small;
  small.color_bgr = cv::Mat(40, 100, CV_8UC3, cv::Scalar(1, 2, 3));
  const std::string msg = input_error([&] { to_net_frame(small, "cam.png"); });
  EXPECT_NE(msg.find("cam.png"), std::string::npos) << msg;
  RgbdFrame nan_depth = f;
  nan_depth.depth_m = f.depth_m.clone();
  nan_depth.depth_m.at<float>(1, 1) = std::nanf("");
  EXPECT_THROW(to_net_frame(nan_depth), InputError);
}

TEST(Preprocess, InputIsChwRgbWithDepthValidityChannel) {
  NetFrame f;
  f.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  f.depth_m = cv::Mat(36, 64, CV_32FC1, cv::Scalar(0.f));
  f.color_bgr.at<cv::Vec3b>(5, 9) = cv::Vec3b(51, 102, 255);  // B, G, R
  f.depth_m.at<float>(5, 9) = 0.8f;
  NormStats s;
  s.mean_rgb = {0.f, 0.f, 0.f};
  s.std_rgb = {1.f, 1.f, 1.f};
  s.depth_mean_m = 0.6f;
  s.depth_std_m = 0.1f;
  const auto x = make_input_chw(f, s);
  ASSERT_EQ(x.size(), std::size_t(5 * 36 * 64));
  const int plane = 36 * 64, i = 5 * 64 + 9;
  EXPECT_FLOAT_EQ(x[0 * plane + i], 1.0f);  // R
  EXPECT_FLOAT_EQ(x[1 * plane + i], 0.4f);  // G
  EXPECT_FLOAT_EQ(x[2 * plane + i], 0.2f);  // B
  EXPECT_NEAR(x[3 * plane + i], 2.0f, 1e-5);
  EXPECT_FLOAT_EQ(x[4 * plane + i], 1.0f);
  // A missing reading: depth channel 0 (the mean) and validity 0, not (0 m - mean) / std.
  EXPECT_FLOAT_EQ(x[3 * plane + i + 1], 0.0f);
  EXPECT_FLOAT_EQ(x[4 * plane + i + 1], 0.0f);
}

TEST(Preprocess, NormStatsMatchAHandComputation) {
  NetFrame a, b;
  a.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(0, 0, 255));
  b.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  a.depth_m = cv::Mat(36, 64, CV_32FC1, cv::Scalar(0.f));
  b.depth_m = a.depth_m.clone();
  a.depth_m.at<float>(0, 0) = 0.5f;
  b.depth_m.at<float>(0, 0) = 0.7f;
  const NormStats s = compute_norm_stats({a, b});
  EXPECT_NEAR(s.mean_rgb[0], 0.5f, 1e-6);  // R: half the pixels 1, half 0
  EXPECT_NEAR(s.std_rgb[0], 0.5f, 1e-6);
  EXPECT_NEAR(s.std_rgb[1], 1e-3f, 1e-9);   // floored
  EXPECT_NEAR(s.depth_mean_m, 0.6f, 1e-6);  // valid readings only
  EXPECT_NEAR(s.depth_std_m, 0.1f, 1e-6);
}

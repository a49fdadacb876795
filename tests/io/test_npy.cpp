#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/npy.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("clearbag_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

npy::Array small_u16() {
  npy::Array a{npy::DType::kUint16, {2, 3}, std::vector<std::uint8_t>(12)};
  for (int i = 0; i < 6; ++i) a.data<std::uint16_t>()[i] = static_cast<std::uint16_t>(1000 * i + 7);
  return a;
}

Session synthetic_session(int index, int n) {
  Session s;
  s.index = index;
  for (int i = 0; i < n; ++i) {
    RgbdFrame f;
    f.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(10 + i, 20, 30));
    f.depth_m = cv::Mat(36, 64, CV_32FC1, cv::Scalar(0.0f));
    f.depth_m.at<float>(5, 7) = 0.431f;
    s.frames.push_back(f);
    s.labels.push_back({10.0 + i, 20.0, 135.0});
  }
  return s;
}
}  // namespace

TEST(Npy, RoundTripKeepsDtypeShapeAndValues) {
  const auto d = temp_dir("npy_rt");
  const auto a = small_u16();
  npy::write((d / "a.npy").string(), a);
  const auto b = npy::read((d / "a.npy").string());
  EXPECT_EQ(b.dtype, a.dtype);
  EXPECT_EQ(b.shape, a.shape);
  EXPECT_EQ(b.bytes, a.bytes);
}

TEST(Npy, HeaderIsPaddedTo64Bytes) {
  const auto d = temp_dir("npy_pad");
  npy::write((d / "a.npy").string(), small_u16());
  EXPECT_EQ((fs::file_size(d / "a.npy") - 12) % 64, 0u);
}

TEST(Npy, TruncatedFileNamesThePathAndTheSizes) {
  const auto d = temp_dir("npy_trunc");
  const std::string p = (d / "a.npy").string();
  npy::write(p, small_u16());
  fs::resize_file(p, fs::file_size(p) - 3);
  const std::string msg = clearbag::test::input_error([&] { npy::read(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(Npy, BadMagicAndMissingFileAreInputErrors) {
  const auto d = temp_dir("npy_magic");
  const std::string p = (d / "junk.npy").string();
  std::ofstream(p) << "this is not numpy";
  EXPECT_NE(clearbag::test::input_error([&] { npy::read(p); }).find("magic"), std::string::npos);
  EXPECT_NE(clearbag::test::input_error([&] {
              npy::read((d / "nope.npy").string());
            }).find("cannot open"),
            std::string::npos);
}

TEST(Npy, WrongDtypeAndShapeAreReported) {
  const auto d = temp_dir("npy_dtype");
  const std::string p = (d / "a.npy").string();
  npy::write(p, small_u16());
  const std::string m1 = clearbag::test::input_error([&] {
    npy::read_checked(p, npy::DType::kFloat64, {0, 3});
  });
  EXPECT_NE(m1.find("wrong dtype"), std::string::npos) << m1;
  EXPECT_NE(m1.find("<f8"), std::string::npos) << m1;
  const std::string m2 = clearbag::test::input_error([&] {
    npy::read_checked(p, npy::DType::kUint16, {0, 4});
  });
  EXPECT_NE(m2.find("wrong shape"), std::string::npos) << m2;
  EXPECT_NE(m2.find("(2, 3)"), std::string::npos) << m2;
}

TEST(Npy, TrailingBytesAreASizeMismatch) {
  const auto d = temp_dir("npy_trail");
  const std::string p = (d / "a.npy").string();
  npy::write(p, small_u16());
  std::ofstream(p, std::ios::app | std::ios::binary) << "xx";
  EXPECT_NE(clearbag::test::input_error([&] { npy::read(p); }).find("size mismatch"),
            std::string::npos);
}

TEST(PaperDataset, SessionRoundTripKeepsFramesAndLabels) {
  const auto d = temp_dir("session_rt");
  const Session s = synthetic_session(3, 4);
  write_session(d.string(), s);
  EXPECT_EQ(list_sessions(d.string()), std::vector<int>{3});
  const Session r = read_session(d.string(), 3);
  ASSERT_EQ(r.frames.size(), 4u);
  ASSERT_EQ(r.labels.size(), 4u);
  EXPECT_EQ(cv::norm(r.frames[2].color_bgr, s.frames[2].color_bgr, cv::NORM_INF), 0.0);
  EXPECT_NEAR(r.frames[1].depth_m.at<float>(5, 7), 0.431f, 1e-6);
  EXPECT_EQ(r.frames[1].depth_m.at<float>(0, 0), 0.0f);
  EXPECT_DOUBLE_EQ(r.labels[3].u_px, 13.0);
  EXPECT_DOUBLE_EQ(r.labels[3].theta_deg, 135.0);
}

TEST(PaperDataset, NanLabelIsRejectedWithTheFileName) {
  const auto d = temp_dir("session_nan");
  Session s = synthetic_session(0, 2);
  s.labels[1].v_px = std::nan("");
  write_session(d.string(), s);
  const std::string msg = clearbag::test::input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find("grasp_targets_0.npy"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
}

TEST(PaperDataset, MismatchedFrameCountsAreRejected) {
  const auto d = temp_dir("session_count");
  write_session(d.string(), synthetic_session(0, 3));
  npy::Array depth{npy::DType::kUint16, {2, 36, 64}, std::vector<std::uint8_t>(2 * 36 * 64 * 2)};
  npy::write((d / "depth_frames_0.npy").string(), depth);
  const std::string msg = clearbag::test::input_error([&] { read_session(d.string(), 0); });
  EXPECT_NE(msg.find("depth_frames_0.npy"), std::string::npos) << msg;
}

TEST(PaperDataset, EmptySessionIsRejected) {
  const auto d = temp_dir("session_empty");
  npy::write((d / "rgb_frames_0.npy").string(), npy::Array{npy::DType::kUint8, {0, 36, 64, 3}, {}});
  EXPECT_NE(clearbag::test::input_error([&] { read_session(d.string(), 0); }).find("empty"),
            std::string::npos);
}

TEST(PaperDataset, ParsesIndexLists) {
  EXPECT_EQ(parse_index_list("0-2,5"), (std::vector<int>{0, 1, 2, 5}));
  EXPECT_EQ(parse_index_list("7,8"), (std::vector<int>{7, 8}));
  EXPECT_THROW(parse_index_list("a-b"), InputError);
  EXPECT_THROW(parse_index_list("5-2"), InputError);
}

TEST(PaperDataset, IndexListsPastTheLargestSessionIndexAreRefusedNotExpanded) {
  EXPECT_EQ(parse_index_list("100000").back(), kMaxSessionIndex);
  EXPECT_THROW(parse_index_list("0-2000000000"), InputError);          // would be 2e9 entries
  EXPECT_THROW(parse_index_list("99999999999999999999"), InputError);  // past int
}

TEST(PaperDataset, ASessionFileNumberPastTheLargestIndexIsAnInputErrorNamingTheFile) {
  const auto d = temp_dir("session_huge_index");
  write_session(d.string(), synthetic_session(0, 1));
  std::ofstream(d / "rgb_frames_99999999999999999999.npy") << "x";
  const std::string msg = clearbag::test::input_error([&] { list_sessions(d.string()); });
  EXPECT_NE(msg.find("rgb_frames_99999999999999999999.npy"), std::string::npos) << msg;
}

TEST(PaperDataset, ReadsTheRealSessionsWhenPresent) {
  const std::string dir = CLEARBAG_REAL_DATA_DIR;
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real data not found at " << dir;
  const auto sessions = read_sessions(dir);
  std::size_t frames = 0;
  for (const auto& s : sessions) {
    frames += s.frames.size();
    EXPECT_EQ(s.frames[0].width(), 64);
    EXPECT_EQ(s.frames[0].height(), 36);
  }
  EXPECT_EQ(sessions.size(), 9u);
  EXPECT_EQ(frames, 259u);
}

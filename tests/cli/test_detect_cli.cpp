// `clearbag detect` as a user runs it: exit codes, JSON keys, messages naming the bad file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/io/image_io.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "cli/cli_run.hpp"

using namespace clearbag;
namespace fs = std::filesystem;

namespace {
using clearbag::testing::CliRun;
using clearbag::testing::run_cli;

fs::path temp_dir(const std::string& name) { return clearbag::testing::cli_temp_dir(name); }

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

// A 64x36 frame of the synthetic scene as the paper's data frames see it.
vision::SyntheticScene data_scene(bool ball) {
  vision::SyntheticScene s = vision::SyntheticScene{}.scaled(0.1);
  s.width_px = 64;
  s.height_px = 36;
  s.ball_centre_px -= Eigen::Vector2d(32, 18);
  for (auto& c : s.creases) c.centre_px -= Eigen::Vector2d(32, 18);
  s.draw_ball = ball;
  return s;
}
}  // namespace

TEST(DetectCli, ExampleWritesFilesAndPrintsJsonWithPose) {
  const fs::path d = temp_dir("example");
  const CliRun r = run_cli("detect --example --example-dir " + d.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  const auto& j = lines[0];
  EXPECT_EQ(j["status"], "ok");
  for (const char* key : {"u", "v", "theta", "p_WG", "score", "proposals"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["u"].get<double>(), 760.0, 2.0);
  EXPECT_NEAR(j["v"].get<double>(), 380.0, 2.0);
  EXPECT_NEAR(j["theta"].get<double>(), 1.0, 0.02);
  // The paper's mapping: x = 0.545 + (u - 640) / 2200, y = 0.086 - (v - 360) / 2200, z = -0.015.
  const auto p = j["p_WG"].get<std::vector<double>>();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 0.545 + (j["u"].get<double>() - 640.0) / 2200.0, 1e-9);
  EXPECT_NEAR(p[1], 0.086 - (j["v"].get<double>() - 360.0) / 2200.0, 1e-9);
  EXPECT_NEAR(p[2], -0.015, 1e-12);
  for (const char* f : {"color.png", "depth.png", "overlay.png"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
}

TEST(DetectCli, ImageFilesGiveTheSameGraspWithEachPlanner) {
  const fs::path d = temp_dir("files");
  ASSERT_EQ(run_cli("detect --example --example-dir " + d.string()).code, 0);
  for (const char* planner : {"classical", "classical-exact", "classical-depth"}) {
    const CliRun r = run_cli("detect --rgb " + (d / "color.png").string() + " --depth " +
                             (d / "depth.png").string() + " --planner " + planner +
                             " --json --overlay " + (d / "ov.png").string());
    ASSERT_EQ(r.code, 0) << planner << ": " << r.err;
    const auto j = json_lines(r.out).at(0);
    EXPECT_EQ(j["planner"], planner);
    EXPECT_NEAR(j["u"].get<double>(), 760.0, 2.0) << planner;
    EXPECT_TRUE(fs::exists(d / "ov.png"));
  }
}

TEST(DetectCli, NoBallExitsOneWithTheReason) {
  const fs::path d = temp_dir("noball");
  vision::SyntheticScene s;
  s.draw_ball = false;
  write_image((d / "c.png").string(), vision::draw_synthetic_frame(s).color_bgr);
  const CliRun r = run_cli("detect --rgb " + (d / "c.png").string() + " --json");
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = json_lines(r.out).at(0);
  EXPECT_EQ(j["status"], "no_ball");
  EXPECT_TRUE(j["u"].is_null());
  EXPECT_TRUE(j["theta"].is_null());
}

TEST(DetectCli, BadInputExitsTwoNamingTheFile) {
  const fs::path d = temp_dir("bad");
  // Missing file.
  CliRun r = run_cli("detect --rgb " + (d / "missing.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  // Not an image.
  std::ofstream(d / "junk.png") << "not a png";
  r = run_cli("detect --rgb " + (d / "junk.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("junk.png"), std::string::npos) << r.err;
  // Depth of the wrong type (8-bit) and of the wrong size.
  const RgbdFrame f = vision::draw_synthetic_frame(data_scene(true));
  write_image((d / "c.png").string(), f.color_bgr);
  write_image((d / "d8.png").string(), cv::Mat(36, 64, CV_8UC1, cv::Scalar(3)));
  r = run_cli("detect --rgb " + (d / "c.png").string() + " --depth " + (d / "d8.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("d8.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("16-bit"), std::string::npos) << r.err;
  write_image((d / "dsize.png").string(), cv::Mat(10, 10, CV_16UC1, cv::Scalar(500)));
  r = run_cli("detect --rgb " + (d / "c.png").string() + " --depth " + (d / "dsize.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("dsize.png"), std::string::npos) << r.err;
  // Unknown planner, no source, a model for a classical planner, a bad config file.
  EXPECT_EQ(run_cli("detect --example --example-dir " + d.string() + " --planner nope").code, 2);
  EXPECT_EQ(run_cli("detect").code, 2);
  EXPECT_EQ(run_cli("detect --example --example-dir " + d.string() + " --model m.pt").code, 2);
  std::ofstream(d / "cfg.json") << R"({"canny_high": -3})";
  r = run_cli("detect --example --example-dir " + d.string() + " --planner-config " +
              (d / "cfg.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("canny_high"), std::string::npos) << r.err;
}

TEST(DetectCli, AllZeroDepthIsAcceptedAndDepthPlannerFallsBack) {
  const fs::path d = temp_dir("zerodepth");
  const RgbdFrame f = vision::draw_synthetic_frame(data_scene(true));
  write_image((d / "c.png").string(), f.color_bgr);
  write_image((d / "z.png").string(), cv::Mat(36, 64, CV_16UC1, cv::Scalar(0)));
  const CliRun a = run_cli("detect --rgb " + (d / "c.png").string() + " --json");
  const CliRun b = run_cli("detect --rgb " + (d / "c.png").string() + " --depth " +
                           (d / "z.png").string() + " --planner classical-depth --json");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(json_lines(a.out).at(0)["u"], json_lines(b.out).at(0)["u"]);
}

TEST(DetectCli, DatasetPrintsOneJsonLinePerFrame) {
  const fs::path d = temp_dir("dataset");
  Session s;
  s.index = 3;
  for (bool ball : {true, false, true}) {
    s.frames.push_back(vision::draw_synthetic_frame(data_scene(ball)));
    s.labels.push_back({44.0, 20.0, 57.0});
  }
  write_session(d.string(), s);
  const CliRun r =
      run_cli("detect --dataset " + d.string() + " --json --overlay-dir " + (d / "ov").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0]["status"], "ok");
  EXPECT_EQ(lines[1]["status"], "no_ball");
  EXPECT_EQ(lines[2]["status"], "ok");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(lines[i]["session"], 3);
    EXPECT_EQ(lines[i]["frame"], i);
    EXPECT_EQ(lines[i]["label"]["theta_deg"], 57.0);
  }
  // 64x36 frames map through the paper's data-frame model: 2.2 px/cm about (32, 18).
  EXPECT_NEAR(lines[0]["u"].get<double>(), 44.0, 1.0);
  const auto p = lines[0]["p_WG"].get<std::vector<double>>();
  EXPECT_NEAR(p[0], 0.545 + (lines[0]["u"].get<double>() - 32.0) / 220.0, 1e-9);
  EXPECT_NE(r.err.find("3 frames"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(d / "ov" / "session_3_frame_1.png"));
}

TEST(DetectCli, DatasetBadInputExitsTwo) {
  const fs::path d = temp_dir("dataset_bad");
  EXPECT_EQ(run_cli("detect --dataset " + (d / "none").string()).code, 2);
  EXPECT_EQ(run_cli("detect --dataset " + d.string()).code, 2);  // no sessions
  Session s;
  s.frames.push_back(vision::draw_synthetic_frame(data_scene(true)));
  write_session(d.string(), s);
  fs::resize_file(d / "rgb_frames_0.npy",
                  fs::file_size(d / "rgb_frames_0.npy") - 100);  // truncated
  const CliRun r = run_cli("detect --dataset " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("rgb_frames_0.npy"), std::string::npos) << r.err;
}

TEST(DetectCli, HelpListsThePlanners) {
  const CliRun r = run_cli("detect --help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"--rgb", "--depth", "--dataset", "--example", "--overlay", "--json",
                        "classical-exact", "classical-depth", "--model"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(DetectCli, PrintedConfigIsAcceptedByConfig) {
  const fs::path d = temp_dir("config");
  const CliRun printed = run_cli("detect --print-config");
  ASSERT_EQ(printed.code, 0) << printed.err;
  EXPECT_EQ(nlohmann::json::parse(printed.out)["canny_high"], 200.0);
  std::ofstream(d / "c.json") << printed.out;
  const CliRun r = run_cli("detect --example --example-dir " + d.string() +
                           " --json --planner-config " + (d / "c.json").string());
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(DetectCli, DatasetSessionsFlagSelectsSessions) {
  const fs::path d = temp_dir("sessions");
  for (int k : {0, 4}) {
    Session s;
    s.index = k;
    s.frames.push_back(vision::draw_synthetic_frame(data_scene(true)));
    write_session(d.string(), s);
  }
  const CliRun all = run_cli("detect --dataset " + d.string() + " --json");
  const CliRun one = run_cli("detect --dataset " + d.string() + " --sessions 4 --json");
  ASSERT_EQ(all.code, 0) << all.err;
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(json_lines(all.out).size(), 2u);
  const auto lines = json_lines(one.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["session"], 4);
  EXPECT_FALSE(lines[0].contains("label"));  // this set has no labels
  EXPECT_EQ(run_cli("detect --dataset " + d.string() + " --sessions 9").code, 2);  // missing
}

TEST(BenchCli, VisionRowsOnFramesFromPngFolderAndNpy) {
  const fs::path d = temp_dir("bench");
  const RgbdFrame f = vision::draw_synthetic_frame(data_scene(true));
  write_image((d / "a.png").string(), f.color_bgr);
  write_image((d / "b.png").string(), f.color_bgr);
  CliRun r = run_cli("bench --frames " + d.string() + " --repetitions 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"classical_ms", "classical_exact_ms", "classical_speedup", "classical_agreement_pct"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["classical_agreement_pct"], 100.0);
  Session s;
  s.frames = {f, f, f};
  write_session((d / "set").string(), s);
  r = run_cli("bench --frames " + (d / "set" / "rgb_frames_0.npy").string() +
              " --repetitions 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["classical_ms"].get<double>(), 0.0);
  // A depth npy is (N, H, W) uint16: the wrong shape and dtype for --frames.
  r = run_cli("bench --frames " + (d / "set" / "depth_frames_0.npy").string() + " --repetitions 3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("depth_frames_0.npy"), std::string::npos) << r.err;
}

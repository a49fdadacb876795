// `clearbag config print` and `--config FILE` end to end: the printed configuration reads back
// unchanged, unknown keys and bad values are refused naming the key and the file, and the file
// reaches the commands that run the system.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"

namespace {
using clearbag::testing::cli_temp_dir;
using clearbag::testing::CliRun;
using clearbag::testing::run_cli;
namespace fs = std::filesystem;

std::string write_file(const std::string& name, const std::string& text) {
  static const fs::path dir = cli_temp_dir("config");  // made (emptied) once per process
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

/// `clearbag <args>` for a configuration file that must be refused: exit 2 and stderr.
std::string refused(const std::string& args) {
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
  return r.err;
}
}  // namespace

TEST(ConfigCli, PrintedConfigurationReadsBackBitForBit) {
  const CliRun defaults = run_cli("config print");
  ASSERT_EQ(defaults.code, 0) << defaults.err;
  const auto j = nlohmann::json::parse(defaults.out);
  for (const char* section :
       {"planners", "cell", "executor", "denoiser", "kinematic_robot", "pipeline"})
    EXPECT_TRUE(j.contains(section)) << section;
  EXPECT_TRUE(j["planners"].contains("classical"));
  EXPECT_TRUE(j["planners"].contains("border"));
  EXPECT_TRUE(j["executor"].contains("controller"));
  EXPECT_EQ(j["cell"]["table_z_m"], -0.028);
  if (j.contains("sim")) {  // built with the simulator
    EXPECT_TRUE(j["sim"].contains("camera"));
    EXPECT_TRUE(j["sim"].contains("bag_params"));
    EXPECT_TRUE(j["sim"]["look"].contains("crinkle_floor"));  // the renderer's look
    EXPECT_FALSE(j["sim"].contains("table_z_m"));             // the cell's
    EXPECT_TRUE(j["trial"].contains("sensor_noise"));
  }
  const std::string path = write_file("defaults.json", defaults.out);
  const CliRun again = run_cli("config print --config " + path);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.out, defaults.out);
  // A changed value survives the round trip too, and only it changes.
  nlohmann::json changed = j;
  changed["executor"]["hold_s"] = 2.5;
  changed["planners"]["border"]["classical"]["canny_high"] = 180.0;
  const std::string path2 = write_file("changed.json", changed.dump(2));
  const CliRun read = run_cli("config print --config " + path2);
  ASSERT_EQ(read.code, 0) << read.err;
  EXPECT_EQ(nlohmann::json::parse(read.out), changed);
}

TEST(ConfigCli, SectionPrintsThatPartOfTheWhole) {
  const auto all = nlohmann::json::parse(run_cli("config print").out);
  const CliRun r = run_cli("config print --section executor");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), all["executor"]);
  EXPECT_NE(refused("config print --section nope").find("nope"), std::string::npos);
}

TEST(ConfigCli, UnknownKeyIsRefusedNamingTheKeyAndTheFile) {
  const std::string top = write_file("top.json", R"({"planner": {}})");
  std::string err = refused("config print --config " + top);
  EXPECT_NE(err.find(top + ": planner: unknown field"), std::string::npos) << err;
  const std::string nested =
      write_file("nested.json", R"({"planners": {"border": {"classical": {"cany_high": 1}}}})");
  err = refused("config print --config " + nested);
  EXPECT_NE(err.find("planners.border.classical.cany_high: unknown field"), std::string::npos)
      << err;
  EXPECT_NE(err.find(nested), std::string::npos) << err;
  const std::string control =
      write_file("control.json", R"({"executor": {"controller": {"gain": 3}}})");
  err = refused("detect --example --example-dir " + cli_temp_dir("config_example").string() +
                " --config " + control);
  EXPECT_NE(err.find("executor.controller.gain: unknown field"), std::string::npos) << err;
}

TEST(ConfigCli, BadValueIsRefusedNamingTheKey) {
  const std::string type = write_file("type.json", R"({"executor": {"hold_s": "long"}})");
  std::string err = refused("config print --config " + type);
  EXPECT_NE(err.find("executor.hold_s: expected a number"), std::string::npos) << err;
  const std::string range =
      write_file("range.json", R"({"planners": {"classical": {"canny_high": -3}}})");
  err = refused("config print --config " + range);
  EXPECT_NE(err.find("canny_high"), std::string::npos) << err;
  const std::string rate = write_file("rate.json", R"({"pipeline": {"frame_rate_hz": 0}})");
  err = refused("config print --config " + rate);
  EXPECT_NE(err.find("frame_rate_hz"), std::string::npos) << err;
  if (nlohmann::json::parse(run_cli("config print").out).contains("sim")) {
    const std::string bag = write_file("bag.json", R"({"sim": {"bag_params": {"nodes_x": 2}}})");
    err = refused("config print --config " + bag);
    EXPECT_NE(err.find("nodes_x"), std::string::npos) << err;
    // Every command that builds a world reads the file before it builds one.
    for (const char* cmd : {"lab pinch", "lab calibrate --seeds 1", "lab realism --n 0",
                            "lab choices --n 0", "sim render", "sim dataset --n 1"}) {
      err = refused(std::string(cmd) + " --config " + bag);
      EXPECT_NE(err.find("nodes_x"), std::string::npos) << cmd << ": " << err;
    }
    const std::string look = write_file("look.json", R"({"sim": {"look": {"haze": 5}}})");
    err = refused("config print --config " + look);
    EXPECT_NE(err.find("haze"), std::string::npos) << err;
  }
  EXPECT_NE(refused("config print --config " + write_file("bad.json", "{")).find("bad.json"),
            std::string::npos);
}

TEST(ConfigCli, TheFileReachesTheCommands) {
  // track: the control sections.
  const std::string robot = write_file("robot.json", R"({"kinematic_robot": {"delay_cycles": 3}})");
  const CliRun track = run_cli("track --config " + robot + " --print-config");
  ASSERT_EQ(track.code, 0) << track.err;
  EXPECT_EQ(nlohmann::json::parse(track.out)["kinematic_robot"]["delay_cycles"], 3);
  // detect: the planners section reaches the planner (no ball colour matches: no ball).
  const std::string dir = cli_temp_dir("config_detect").string();
  const CliRun found = run_cli("detect --example --example-dir " + dir + " --json");
  ASSERT_EQ(found.code, 0) << found.err;
  const std::string blind = write_file(
      "blind.json",
      R"({"planners": {"classical": {"ball_hsv_low": [0, 0, 0], "ball_hsv_high": [0, 0, 0]}}})");
  const CliRun none =
      run_cli("detect --example --example-dir " + dir + " --json --config " + blind);
  EXPECT_EQ(none.code, 1) << none.out << none.err;
  EXPECT_NE(none.out.find("no_ball"), std::string::npos) << none.out;
}

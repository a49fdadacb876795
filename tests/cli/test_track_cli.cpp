// `clearbag track` end to end: runs the binary, checks exit codes and the JSON keys.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli/cli_run.hpp"

namespace {
using clearbag::testing::CliRun;
/// stdout and stderr together.
CliRun run_cli(const std::string& args) { return clearbag::testing::run_cli(args, true); }
// the number after "key": in a one-line JSON object
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}
}  // namespace

TEST(TrackCli, ReachesAPaperGraspAndPrintsTheJsonKeys) {
  const CliRun r = run_cli("track --goal 0.545,0.086,-0.015,1.0 --duration 5 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_LT(json_number(r.out, "final_position_error_m"), 1e-3) << r.out;
  EXPECT_LT(json_number(r.out, "final_angle_error_rad"), 0.01) << r.out;
  const double ratio = json_number(r.out, "max_joint_speed_ratio");
  EXPECT_GT(ratio, 0.0);
  EXPECT_LE(ratio, 1.0);
  EXPECT_NE(r.out.find("\"status_counts\":{"), std::string::npos) << r.out;
  EXPECT_EQ(json_number(r.out, "nan_rejected"), 0.0) << r.out;
}

TEST(TrackCli, NaNGoalIsBadInputWithExitCode2) {
  const CliRun r = run_cli("track --goal 0.5,nan,0,0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("goal y"), std::string::npos) << r.out;
  const CliRun inf = run_cli("track --goal 0.5,0.1,1e999,0");
  EXPECT_EQ(inf.code, 2) << inf.out;
  EXPECT_NE(inf.out.find("goal z '1e999' is not a finite number"), std::string::npos) << inf.out;
}

TEST(TrackCli, MalformedGoalIsBadInput) {
  EXPECT_EQ(run_cli("track --goal 0.5,0.1").code, 2);
  EXPECT_EQ(run_cli("track --goal 0.5,0.1,abc,0").code, 2);
  EXPECT_EQ(run_cli("track --goal 0.5,0.1,0,0 --rate 0").code, 2);
}

TEST(TrackCli, UnreachableGoalFailsWithExitCode3) {
  CliRun r = run_cli("track --goal 3,0,0,0 --json");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("unreachable"), std::string::npos) << r.out;
  r = run_cli("track --goal 0.5,0.1,-0.2,0");  // below the workspace floor
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("floor"), std::string::npos) << r.out;
}

TEST(TrackCli, HelpDescribesTheExitCodes) {
  const CliRun r = run_cli("track --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--goal"), std::string::npos);
  EXPECT_NE(r.out.find("3 goal not reached"), std::string::npos) << r.out;
}

TEST(TrackCli, SequenceRunsTheGraspPhasesAndLogsThem) {
  CliRun r = run_cli("track --goal 0.6,0.05,-0.015,2.5 --sequence --duration 4 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"success\":true"), std::string::npos) << r.out;
  for (const char* phase : {"\"to\":\"pre_grasp\"", "\"to\":\"descend\"", "\"to\":\"close\"",
                            "\"to\":\"lift\"", "\"to\":\"hold\"", "\"to\":\"done\""})
    EXPECT_NE(r.out.find(phase), std::string::npos) << phase << " in " << r.out;
  // nothing between the fingers: aborts with the reason, exit 3
  r = run_cli("track --goal 0.6,0.05,-0.015,2.5 --sequence --duration 4 --object-width 0 --json");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("closed on nothing"), std::string::npos) << r.out;
}

#include <fstream>

TEST(TrackCli, ConfigFileRoundTripsAndUnknownFieldsAreBadInput) {
  const CliRun defaults = run_cli("track --print-config");
  ASSERT_EQ(defaults.code, 0) << defaults.out;
  EXPECT_NE(defaults.out.find("\"floor_z_m\": -0.02"), std::string::npos) << defaults.out;
  const std::string path = ::testing::TempDir() + "clearbag_control_config.json";
  {
    std::ofstream f(path);
    f << defaults.out;
  }
  const CliRun again = run_cli("track --config " + path + " --print-config");
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out, defaults.out);  // everything it prints, it reads back unchanged
  {
    std::ofstream f(path);
    f << R"({"executor": {"controller": {"kp": 0.8, "gain": 3}}})";
  }
  const CliRun bad = run_cli("track --config " + path + " --goal 0.545,0.086,-0.015,0");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("executor.controller.gain: unknown field"), std::string::npos) << bad.out;
  {
    std::ofstream f(path);
    f << R"({"executor": {"controller": {"kd": [0.4, 0.4]}}})";
  }
  const CliRun shape = run_cli("track --config " + path + " --goal 0.545,0.086,-0.015,0");
  EXPECT_EQ(shape.code, 2) << shape.out;
  EXPECT_NE(shape.out.find("executor.controller.kd: expected an array of 6 numbers"),
            std::string::npos)
      << shape.out;
}

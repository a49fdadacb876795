// `clearbag calibrate`: the simulated views saved as a folder calibrate to the same camera pose
// from the folder, the pose file drives the hover check, and bad input exits 2 with a reason.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/cli_run.hpp"

using clearbag::testing::run_cli;

#ifdef CLEARBAG_HAVE_CALIB_SIM
TEST(CalibrateCli, SimViewsSavedAsAFolderGiveTheSameCameraPoseAndDriveTheHoverCheck) {
  const auto dir = clearbag::testing::cli_temp_dir("calibrate");
  const std::string views = (dir / "views").string(), pose = (dir / "camera_pose.json").string();
  const auto sim = run_cli(
      "calibrate hand-eye --sim --poses 6 --seed 2 --width 640 --height 360 --json --save " +
      views);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto s = nlohmann::json::parse(sim.out);
  EXPECT_EQ(s["poses"], 6);
  EXPECT_LT(s["position_error_m"].get<double>(), 0.005);
  EXPECT_LT(s["rotation_error_rad"].get<double>(), 0.01);
  const auto folder = run_cli("calibrate hand-eye --json --folder " + views + " --output " + pose);
  ASSERT_EQ(folder.code, 0) << folder.err;
  const auto f = nlohmann::json::parse(folder.out);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(f["X_WC"]["p_WC_m"][i].get<double>(), s["X_WC"]["p_WC_m"][i].get<double>(), 1e-6);
  const auto hover = run_cli("calibrate hover --json --pixel 320 180 --camera-pose " + pose +
                             " --intrinsics " + views + "/views.json");
  ASSERT_EQ(hover.code, 0) << hover.err;
  const auto h = nlohmann::json::parse(hover.out);
  EXPECT_TRUE(h["reached"].get<bool>());
  EXPECT_NEAR(h["p_WE_final_m"][2].get<double>() - h["p_W_table_m"][2].get<double>(), 0.05, 1e-3);
  EXPECT_LE(h["max_joint_speed_ratio"].get<double>(), 0.3 + 1e-9);
}
#endif

TEST(CalibrateCli, AMissingFolderOrBothSourcesExitWithBadInput) {
  const auto missing = run_cli("calibrate hand-eye --folder /nonexistent/views");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/views/views.json"), std::string::npos) << missing.err;
  EXPECT_EQ(run_cli("calibrate hand-eye --sim --folder /tmp").code, 2);
}

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/vision/classical_config.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::vision;

namespace {
std::string validate_message(const ClassicalConfig& c) {
  return clearbag::test::config_error([&] { c.validate(); });
}
}  // namespace

TEST(ClassicalConfig, DefaultsAreThePapersAndValid) {
  const ClassicalConfig c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(c.gaussian_kernel_px, 7);
  EXPECT_EQ(c.canny_low, 100.0);
  EXPECT_EQ(c.canny_high, 200.0);
  EXPECT_EQ(c.ball_median_kernel_px, 15);
  EXPECT_EQ(c.ball_hsv_low, (std::array<int, 3>{9, 50, 50}));
  EXPECT_EQ(c.ball_hsv_high, (std::array<int, 3>{50, 255, 255}));
  EXPECT_EQ(c.ball_erode_iterations, 2);
  EXPECT_EQ(c.ball_dilate_iterations, 2);
  EXPECT_EQ(c.ball_min_radius_px, 20.0);
  EXPECT_EQ(c.min_perimeter_px, 200.0);
  EXPECT_EQ(c.ball_clearance_factor, 1.1);
}

TEST(ClassicalConfig, ValidateNamesTheBadField) {
  ClassicalConfig c;
  c.gaussian_kernel_px = 6;
  EXPECT_NE(validate_message(c).find("gaussian_kernel_px"), std::string::npos);
  c = {};
  c.canny_high = 50;
  EXPECT_NE(validate_message(c).find("canny_high"), std::string::npos);
  c = {};
  c.ball_hsv_high[0] = 5;
  EXPECT_NE(validate_message(c).find("ball_hsv_high[0]"), std::string::npos);
  c = {};
  c.ball_hsv_low[1] = 300;
  EXPECT_NE(validate_message(c).find("ball_hsv_low[1]"), std::string::npos);
  c = {};
  c.min_perimeter_px = std::nan("");
  EXPECT_NE(validate_message(c).find("min_perimeter_px"), std::string::npos);
  c = {};
  c.depth_table_quantile = 1.5;
  EXPECT_NE(validate_message(c).find("depth_table_quantile"), std::string::npos);
  c = {};
  c.max_proposals = 0;
  EXPECT_NE(validate_message(c).find("max_proposals"), std::string::npos);
}

TEST(ClassicalConfig, JsonRoundTripKeepsEveryField) {
  ClassicalConfig c;
  c.canny_low = 80;
  c.ball_hsv_low = {5, 60, 70};
  c.depth_weight = 2.5;
  const ClassicalConfig d = classical_config_from_json(to_json(c));
  EXPECT_EQ(to_json(d), to_json(c));
  EXPECT_EQ(d.canny_low, 80);
  EXPECT_EQ(d.ball_hsv_low, (std::array<int, 3>{5, 60, 70}));
}

TEST(ClassicalConfig, JsonRejectsUnknownKeysWrongTypesAndBadValues) {
  auto message = [](const nlohmann::json& j) {
    return clearbag::test::config_error([&] { classical_config_from_json(j); });
  };
  EXPECT_NE(message({{"cany_low", 3}}).find("cany_low"), std::string::npos);
  EXPECT_NE(message({{"canny_low", "high"}}).find("canny_low"), std::string::npos);
  EXPECT_NE(message({{"gaussian_kernel_px", 4}}).find("gaussian_kernel_px"), std::string::npos);
  EXPECT_EQ(classical_config_from_json({{"canny_low", 90}}).canny_high, 200.0);  // others default
}

TEST(ClassicalConfig, LoadNamesTheFile) {
  const auto path = (std::filesystem::temp_directory_path() / "clearbag_bad_config.json").string();
  std::ofstream(path) << "{ not json";
  const std::string msg = clearbag::test::input_error([&] { load_classical_config(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << "'" << msg << "'";
  EXPECT_THROW(load_classical_config(path + ".missing"), InputError);
}

TEST(ClassicalConfig, IntegerFieldsTakeOnlyIntegersInRange) {
  // A JSON float read into an int is a plain cast, undefined beyond int's range: refused instead.
  auto message = [](const nlohmann::json& j) {
    return clearbag::test::config_error([&] { classical_config_from_json(j); });
  };
  EXPECT_NE(message({{"depth_min_window_samples", 1e300}}).find("depth_min_window_samples"),
            std::string::npos);
  EXPECT_NE(message({{"depth_min_window_samples", 4294967296LL}}).find("range"), std::string::npos);
  EXPECT_NE(message({{"ball_hsv_low", {1e300, 0, 0}}}).find("ball_hsv_low"), std::string::npos);
  EXPECT_NE(message({{"ball_hsv_low", {1, 2}}}).find("3 elements"), std::string::npos);
  EXPECT_EQ(classical_config_from_json({{"depth_min_window_samples", 4}}).depth_min_window_samples,
            4);
}

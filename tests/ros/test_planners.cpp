// The vision node's planners by name: every planner of the CLI (planners::planner_names()), so the
// real robot runs what the simulated trials measured, plus the plumbing planner image_centre.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/ros/planners.hpp"
#include "common/test_util.hpp"

namespace cr = clearbag::ros;

TEST(RosPlanners, TheVisionNodeBuildsEveryPlannerOfTheCliByItsName) {
  const auto names = cr::planner_names();
  for (const auto& [name, description] : clearbag::planners::planner_names()) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    if (name == "learned") continue;  // its default model is trained at first use: below, with a file
    const auto planner = cr::make_planner(name);
    ASSERT_TRUE(planner);
    EXPECT_EQ(planner->name(), name);
  }
  EXPECT_EQ(cr::make_planner("image_centre")->name(), "image_centre");
}

TEST(RosPlanners, AnUnknownPlannerIsAConfigErrorListingTheKnownOnes) {
  const std::string msg = clearbag::test::config_error([] { cr::make_planner("grabby"); });
  EXPECT_NE(msg.find("grabby"), std::string::npos) << "no ConfigError naming it: " << msg;
  for (const auto& n : cr::planner_names()) EXPECT_NE(msg.find(n), std::string::npos) << msg;
}

TEST(RosPlanners, PlannerModelReachesTheLearnedPlannerAndIsRefusedByOthers) {
  const auto dir = clearbag::test::temp_dir("ros_planners");
  const std::string path = (dir / "corrupt.cbm").string();
  std::ofstream(path) << "not a model";
  for (const std::string name : {"classical", "border", "learned"}) {
    const auto names = cr::planner_names();
    if (std::find(names.begin(), names.end(), name) == names.end()) continue;  // learn not built
    const std::string msg = clearbag::test::input_error([&] { cr::make_planner(name, "", path); });
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
  }
  EXPECT_NE(clearbag::test::input_error([&] { cr::make_planner("image_centre", "", path); }), "");
}

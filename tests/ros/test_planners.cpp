// The vision node's planners by name: the one registry of clearbag (planners::make_planner), so
// the real robot runs what the CLI and the simulated trials run, plumbing planner image_centre
// included; the node's configuration refuses a name the registry does not know.
#include <gtest/gtest.h>

#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/ros/ros_config.hpp"
#include "common/test_util.hpp"

namespace cr = clearbag::ros;
using clearbag::planners::make_planner;

TEST(RosPlanners, TheVisionNodeBuildsEveryPlannerOfTheCliByItsName) {
  bool image_centre = false;
  for (const auto& [name, description] : clearbag::planners::planner_names()) {
    image_centre = image_centre || name == "image_centre";
    if (name == "learned")
      continue;  // its default model is trained at first use: below, with a file
    cr::VisionNodeConfig c;
    c.planner = name;
    EXPECT_NO_THROW(c.validate()) << name;
    const auto planner = make_planner({name, "", ""});
    ASSERT_TRUE(planner);
    EXPECT_EQ(planner->name(), name);
  }
  EXPECT_TRUE(image_centre);
}

TEST(RosPlanners, AnUnknownPlannerIsAConfigErrorListingTheKnownOnes) {
  cr::VisionNodeConfig c;
  c.planner = "grabby";
  const std::string msg = clearbag::test::config_error([&] { c.validate(); });
  EXPECT_NE(msg.find("grabby"), std::string::npos) << "no ConfigError naming it: " << msg;
  for (const auto& [name, description] : clearbag::planners::planner_names())
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
}

TEST(RosPlanners, PlannerModelReachesTheLearnedPlannerAndIsRefusedByOthers) {
  const auto dir = clearbag::test::temp_dir("ros_planners");
  const std::string path = (dir / "corrupt.cbm").string();
  std::ofstream(path) << "not a model";
  bool have_learned = false;
  for (const auto& [name, description] : clearbag::planners::planner_names())
    have_learned = have_learned || name == "learned";
  for (const std::string name : {"classical", "border", "learned"}) {
    if (name == "learned" && !have_learned) continue;  // learn not built
    const std::string msg = clearbag::test::input_error([&] { make_planner({name, path, ""}); });
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
  }
  EXPECT_NE(clearbag::test::input_error([&] { make_planner({"image_centre", path, ""}); }), "");
}

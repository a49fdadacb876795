// The one table of planners by name that the CLI, the simulated trials and the ROS vision node
// build from.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "clearbag/planners/planner_registry.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using planners::make_planner;
using planners::PlannerOptions;

namespace {
std::set<std::string> listed_names() {
  std::set<std::string> names;
  for (const auto& [name, description] : planners::planner_names()) {
    EXPECT_FALSE(description.empty()) << name;
    EXPECT_TRUE(names.insert(name).second) << name << " is listed twice";
  }
  return names;
}
}  // namespace

TEST(PlannerRegistry, ListsTheClassicalBorderAndLearnedPlannersOnce) {
  const std::set<std::string> names = listed_names();
  for (const char* n : {"classical", "classical-exact", "classical-depth", "border"})
    EXPECT_TRUE(names.count(n)) << n;
#ifdef CLEARBAG_HAVE_LEARN
  EXPECT_TRUE(names.count("learned"));
#else
  EXPECT_FALSE(names.count("learned"));
#endif
}

TEST(PlannerRegistry, EachNameBuildsThePlannerOfThatName) {
  for (const std::string& name : listed_names()) {
    if (name == "learned") continue;  // its default model is trained at first use (slow): below
    const auto planner = make_planner(PlannerOptions{name, "", ""});
    ASSERT_TRUE(planner) << name;
    EXPECT_EQ(planner->name(), name);
  }
}

TEST(PlannerRegistry, TheDefaultClassicalPlannerFindsTheCreaseOfASyntheticFrame) {
  const auto planner = make_planner(PlannerOptions{});
  const PlanResult r = planner->plan(vision::draw_synthetic_frame(vision::SyntheticScene{}));
  EXPECT_TRUE(r.found()) << r.no_grasp_reason;
}

TEST(PlannerRegistry, AnUnknownNameIsAnInputErrorListingTheKnownOnes) {
  const std::string msg = test::input_error([] { make_planner(PlannerOptions{"grabby", "", ""}); });
  EXPECT_NE(msg.find("'grabby'"), std::string::npos) << msg;
  for (const std::string& name : listed_names())
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
}

TEST(PlannerRegistry, AModelForAPlannerWithoutOneIsRefusedNamingTheFile) {
  for (const char* name : {"classical", "border"}) {
    const std::string msg = test::input_error([&] {
      make_planner(PlannerOptions{name, "weights.cbm", ""});
    });
    EXPECT_NE(msg.find("weights.cbm"), std::string::npos) << msg;
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

TEST(PlannerRegistry, AMissingConfigFileIsAnInputErrorNamingIt) {
  for (const char* name : {"classical", "border"}) {
    const std::string msg = test::input_error([&] {
      make_planner(PlannerOptions{name, "", "/nonexistent/cfg.json"});
    });
    EXPECT_NE(msg.find("/nonexistent/cfg.json"), std::string::npos) << name << ": " << msg;
  }
}

#ifdef CLEARBAG_HAVE_LEARN
TEST(PlannerRegistry, TheLearnedPlannerRefusesACorruptModelFileNamingIt) {
  const auto dir = test::temp_dir("planner_registry");
  const std::string path = (dir / "corrupt.cbm").string();
  std::ofstream(path) << "not a model";
  const std::string msg = test::input_error([&] {
    make_planner(PlannerOptions{"learned", path, ""});
  });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
}

TEST(PlannerRegistry, TheLearnedPlannerTakesNoConfigFile) {
  const std::string msg = test::input_error([] {
    make_planner(PlannerOptions{"learned", "", "cfg.json"});
  });
  EXPECT_NE(msg.find("cfg.json"), std::string::npos) << msg;
}
#endif

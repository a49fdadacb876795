// The train / eval commands end to end on a tiny synthetic data set, and training at first use.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/learn/model.hpp"
#include "common/test_util.hpp"
#include "synthetic.hpp"

using namespace clearbag;
using namespace clearbag::learn;
namespace fs = std::filesystem;
using test::slurp;

namespace {
fs::path make_dataset(const std::string& name, int sessions, int frames) {
  const fs::path d = test::temp_dir("learn_" + name);
  for (int k = 0; k < sessions; ++k)
    write_session(d.string(), synth::to_session(synth::synthetic_set(frames, 100 + k), k));
  return d;
}
int run(const std::string& cmd) { return std::system(cmd.c_str()); }
}  // namespace

TEST(LearnCli, TrainThenEvalWritesModelCurveSheetAndJsonKeys) {
  if (!fs::exists(CLEARBAG_CLI)) GTEST_SKIP() << CLEARBAG_CLI << " not built";
  const fs::path d = make_dataset("cli", 3, 6);
  const std::string cli = CLEARBAG_CLI;
  const fs::path model = d / "m.cbm";
  ASSERT_EQ(run(cli + " train --quiet --data " + d.string() +
                " --sessions 0-1 --val-sessions 2 --epochs 2 --out " + model.string() + " > " +
                (d / "train.txt").string() + " 2>&1"),
            0)
      << slurp(d / "train.txt");
  EXPECT_TRUE(fs::exists(model));
  EXPECT_TRUE(fs::exists(d / "m_curve.csv"));
  EXPECT_TRUE(fs::exists(d / "m_curve.png"));
  ASSERT_EQ(run(cli + " eval --json --model " + model.string() + " --data " + d.string() +
                " --sheet " + (d / "sheet.png").string() + " > " + (d / "eval.json").string()),
            0);
  const auto j = nlohmann::json::parse(slurp(d / "eval.json"));
  for (const char* k :
       {"frames", "mean_px", "median_px", "mean_angle_deg", "hit_rate", "top3_hit_rate"}) {
    EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_TRUE(j["baselines"]["mean"].contains(k)) << k;
  }
  EXPECT_TRUE(j["baselines"].contains("classical"));
  EXPECT_EQ(j["frames"], 6);  // the model's validation session
  EXPECT_TRUE(fs::exists(d / "sheet.png"));
  // A corrupt model is a bad-input exit (2) whose message names the file.
  { std::ofstream(d / "bad.cbm") << "CBMODEL\n\x01"; }
  EXPECT_EQ(WEXITSTATUS(run(cli + " eval --model " + (d / "bad.cbm").string() + " --data " +
                            d.string() + " 2> " + (d / "err.txt").string())),
            2);
  EXPECT_NE(slurp(d / "err.txt").find("bad.cbm"), std::string::npos);
  // Overlapping training and validation sessions are refused.
  EXPECT_EQ(WEXITSTATUS(run(cli + " train --quiet --data " + d.string() +
                            " --sessions 0-1 --val-sessions 1 --out " + (d / "x.cbm").string() +
                            " 2> /dev/null")),
            2);
}

TEST(LearnCli, TrainWithNoModelFlagsTrainsTheDefaultConfiguration) {
  if (!fs::exists(CLEARBAG_CLI)) GTEST_SKIP() << CLEARBAG_CLI << " not built";
  const fs::path d = make_dataset("cli_defaults", 3, 4);
  const fs::path model = d / "m.cbm";
  ASSERT_EQ(run(std::string(CLEARBAG_CLI) + " train --quiet --data " + d.string() +
                " --sessions 0-1 --val-sessions 2 --out " + model.string() + " > " +
                (d / "train.txt").string() + " 2>&1"),
            0)
      << slurp(d / "train.txt");
  const auto m = GraspModel::load(model.string());
  const LearnConfig defaults;
  EXPECT_EQ(m.info().architecture, Architecture::kHeatmap);
  EXPECT_EQ(m.info().epochs, defaults.effective_epochs());
  EXPECT_EQ(m.info().config.coord_channels, defaults.coord_channels);
  EXPECT_EQ(m.info().config.heatmap_sigma_px, defaults.heatmap_sigma_px);
  EXPECT_EQ(m.info().config.rank, defaults.rank);
  EXPECT_EQ(m.info().config.angle_source, defaults.angle_source);
  EXPECT_EQ(m.info().config.augment, defaults.augment);
  EXPECT_EQ(m.info().config.test_time_flips, defaults.test_time_flips);
  // --coords asks for the coordinate channels; with --no-coords it is a contradiction.
  EXPECT_EQ(WEXITSTATUS(run(std::string(CLEARBAG_CLI) + " train --quiet --data " + d.string() +
                            " --sessions 0-1 --val-sessions 2 --coords --no-coords --out " +
                            (d / "x.cbm").string() + " 2> /dev/null")),
            2);
}

TEST(LearnedPlanner, DefaultModelIsTrainedAtFirstUseAndThenReused) {
  const fs::path d = make_dataset("first_use", 9, 2);
  const fs::path model = d / "cache" / "default.cbm";
  setenv("CLEARBAG_MODEL", model.c_str(), 1);
  setenv("CLEARBAG_REAL_DATA_DIR", d.c_str(), 1);
  EXPECT_EQ(default_model_path(), model.string());
  LearnConfig quick;
  quick.epochs = 2;  // the default trains 20 epochs on sessions 0-6; 2 keep the test short
  EXPECT_EQ(ensure_default_model({}, quick), model.string());
  ASSERT_TRUE(fs::exists(model));
  const auto t = fs::last_write_time(model);
  auto again = make_learned_planner("");  // reuses the file
  EXPECT_EQ(fs::last_write_time(model), t);
  RgbdFrame f;
  const auto set = synth::synthetic_set(1, 9);
  f.color_bgr = set.frames[0].color_bgr;
  f.depth_m = set.frames[0].depth_m;
  EXPECT_TRUE(again->plan(f).found());
  unsetenv("CLEARBAG_MODEL");
  unsetenv("CLEARBAG_REAL_DATA_DIR");
}

TEST(LearnCli, TrainTakesAllSessionsOfAFolderAndTheLastOnesForValidation) {
  // A folder of single-frame sessions with gaps, as `clearbag sim dataset` writes it.
  const fs::path d = test::temp_dir("learn_all_sessions");
  for (int k : {0, 2, 3, 7})
    write_session(d.string(), synth::to_session(synth::synthetic_set(1, 200 + k), k));
  const std::string cli = CLEARBAG_CLI;
  const fs::path model = d / "m.cbm";
  ASSERT_EQ(WEXITSTATUS(run(cli + " train --quiet --epochs 1 --data " + d.string() +
                            " --sessions all --val-sessions last:1 --out " + model.string() +
                            " > /dev/null 2>&1")),
            0);
  const auto m = GraspModel::load(model.string());
  EXPECT_EQ(m.info().train_sessions, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(m.info().val_sessions, (std::vector<int>{7}));
  // last:N must leave at least one training session.
  EXPECT_EQ(WEXITSTATUS(run(cli + " train --quiet --epochs 1 --data " + d.string() +
                            " --sessions all --val-sessions last:4 --out " + model.string() +
                            " 2> /dev/null")),
            2);
}

namespace {
// Sets an environment variable for one scope and restores it afterwards.
struct ScopedEnv {
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      setenv(name_.c_str(), old_.c_str(), 1);
    else
      unsetenv(name_.c_str());
  }
  std::string name_, old_;
  bool had_ = false;
};
}  // namespace

TEST(LearnedPlanner, ShippedModelIsTheDefaultWhenNoModelIsNamed) {
  if (!fs::exists(shipped_model_path()))
    GTEST_SKIP() << shipped_model_path() << " is not there (see docs/learn.md to make it)";
  const fs::path d = test::temp_dir("learn_shipped");
  // No $CLEARBAG_MODEL, an empty cache and no data to train from: only the shipped model is left.
  ScopedEnv model("CLEARBAG_MODEL", nullptr), cache("XDG_CACHE_HOME", d.c_str()),
      data("CLEARBAG_REAL_DATA_DIR", (d / "missing").c_str());
  EXPECT_EQ(ensure_default_model(), shipped_model_path());
  const auto shipped = GraspModel::load(shipped_model_path());
  EXPECT_EQ(shipped.info().architecture, Architecture::kHeatmap);
  EXPECT_LT(fs::file_size(shipped_model_path()), 4u << 20);  // a few MB at most
  auto planner = make_learned_planner("");
  RgbdFrame f;
  const auto set = synth::synthetic_set(1, 9);
  f.color_bgr = set.frames[0].color_bgr;
  f.depth_m = set.frames[0].depth_m;
  const auto r = planner->plan(f);
  ASSERT_TRUE(r.found());
  for (std::size_t i = 0; i < r.proposals.size(); ++i) {
    EXPECT_TRUE(r.proposals[i].uv_px.allFinite());
    EXPECT_GE(r.proposals[i].uv_px.x(), 0);
    EXPECT_LE(r.proposals[i].uv_px.x(), kNetWidth - 1);
    if (i > 0) EXPECT_LE(*r.proposals[i].score, *r.proposals[i - 1].score);
  }
  EXPECT_FALSE(fs::exists(d / "clearbag"));  // nothing was trained into the cache
}

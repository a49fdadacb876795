// `clearbag sim` and `clearbag lab` as a user runs them: bad bag sizes name the option, a sweep
// will not resume into a folder whose trials were made with another world, --model is recorded, and
// the research commands sit under `lab`, after the user's commands in --help, and `lab realism`
// measures the frames a pinch trial's planner sees.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "clearbag/io/paper_dataset.hpp"
#include "cli/cli_run.hpp"

namespace fs = std::filesystem;
using clearbag::testing::CliRun;
using clearbag::testing::run_cli;

namespace {
/// The binary is built without the simulator where MuJoCo is missing.
bool have_sim() { return run_cli("sim --help").code == 0; }

/// A shard that holds none of the matrix's trials: the sweep checks and writes its config and runs
/// nothing (with `tips` of two, two trials for shards 0 and 1 of 3).
std::string empty_sweep(const fs::path& out, const std::string& extra = "",
                        const std::string& tips = "tape") {
  return "sim sweep --planners border --tips " + tips +
         " --bag flat -n 1 --shard 2/3 --quiet --out " + out.string() + " " + extra;
}
}  // namespace

TEST(SimCli, BagSizeThatDoesNotParseExitsTwoNamingTheOption) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("sim_size");
  for (const std::string bad : {"25", "25x", "0x27", "25x27x3", "axb"}) {
    const CliRun r = run_cli(empty_sweep(dir / "s", "--bag-size-cm " + bad));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--bag-size-cm"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  }
  for (const std::string bad : {"12.5x13", "1e20x13"}) {
    const CliRun r = run_cli(empty_sweep(dir / "s", "--bag-nodes " + bad));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--bag-nodes"), std::string::npos) << r.err;
  }
  fs::remove_all(dir);
}

TEST(SimCli, TooFewBagParticlesExitTwoNamingTheField) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("sim_nodes");
  for (const char* cmd :
       {"lab calibrate --seeds 1 --spots flat --tips tape --cache '' --bag-nodes 3x11",
        "sim render --cache '' --bag-nodes 3x11"}) {
    const CliRun r = run_cli(std::string(cmd) + " --out " + (dir / "o").string());
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("nodes_x"), std::string::npos) << cmd << ": " << r.err;
  }
  fs::remove_all(dir);
}

TEST(SimCli, SweepResumesOnlyIntoAFolderMadeWithTheSameWorld) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("sim_resume");
  const auto out = dir / "sweep";
  // A smaller 18 x 20 cm bag against the default recorded one.
  const std::string world = "--bag-size-cm 18x20 --bag-nodes 10x11";
  const CliRun first = run_cli(empty_sweep(out, world));
  ASSERT_EQ(first.code, 0) << first.err;
  std::ifstream in((out / "config.json").string());
  const auto config = nlohmann::json::parse(in);
  ASSERT_TRUE(config.contains("bag_params")) << config.dump();
  EXPECT_DOUBLE_EQ(config["bag_params"]["size_x_m"].get<double>(), 0.18);
  EXPECT_EQ(config["bag_params"]["nodes_y"].get<int>(), 11);
  ASSERT_TRUE(config.contains("runaway_rule")) << config.dump();  // recorded always, as the bag
  EXPECT_EQ(config["runaway_rule"]["max_speed_steps"].get<int>(), 3);
  // The same world with a larger matrix resumes; another bag, h_min, capture share, ball contact
  // or the default bag does not, and the refusal names the setting.
  const CliRun more = run_cli(empty_sweep(out, world, "tape,rubber"));
  EXPECT_EQ(more.code, 0) << more.err;
  // Setting the default share explicitly is the same world (the value recorded by the first run).
  ASSERT_TRUE(config.contains("tape_fold_force_share")) << config.dump();
  std::ostringstream share;
  share << std::setprecision(17) << config["tape_fold_force_share"].get<double>();
  const CliRun same_share = run_cli(empty_sweep(out, world + " --tape-fold-share " + share.str()));
  EXPECT_EQ(same_share.code, 0) << same_share.err;
  const std::vector<std::pair<std::string, std::string>> others = {
      {"--bag-size-cm 18x20 --bag-nodes 10x12", "bag_params"},
      {world + " --h-min-scale 1.25", "h_min"},
      {world + " --tape-fold-share 0.02", "tape_fold_force_share"},
      {world + " --ball-contact-radius-mm 2", "ball_contact_radius_m"},
      {world + " --max-speed-steps 1",
       "runaway_rule"},  // the one-step rule: another world's outcomes
      {"", "bag_params"}};
  for (const auto& [other, key] : others) {
    const CliRun r = run_cli(empty_sweep(out, other));
    EXPECT_EQ(r.code, 2) << other << ": " << r.err;
    EXPECT_NE(r.err.find("use another --out"), std::string::npos) << other << ": " << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << other << ": " << r.err;
  }
  fs::remove_all(dir);
}

namespace {
/// FNV-1a (64 bit) of a file's bytes in hex, written out here as the reference for the CLI's.
std::string fnv1a_hex(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  for (char c; in.get(c);) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}
}  // namespace

// `--model` picks the learned planner's weights for trials and sweeps: config.json names the file
// and its bytes' fingerprint, so a resume with other weights (or the default model) is refused, and
// a --model that no planner of the run reads is an error, not silently ignored.
TEST(SimCli, SweepRecordsTheLearnedPlannersModelAndRefusesAModelNoPlannerReads) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  if (run_cli("detect --help").out.find("learned:") == std::string::npos)
    GTEST_SKIP() << "clearbag built without the learned planner";
  const fs::path shipped = fs::path(CLEARBAG_SOURCE_DIR) / "models" / "heatmap_sim.cbm";
  if (!fs::exists(shipped)) GTEST_SKIP() << shipped << " absent";
  const auto dir = clearbag::testing::cli_temp_dir("sim_model");
  const fs::path model = dir / "weights.cbm";
  fs::copy_file(shipped, model);
  const auto sweep = [&](const std::string& planners, const std::string& extra) {
    return "sim sweep --planners " + planners +
           " --tips tape --bag flat -n 1 --shard 2/3 --quiet --out " + (dir / "sweep").string() +
           " " + extra;
  };
  const CliRun first = run_cli(sweep("learned,border", "--model " + model.string()));
  ASSERT_EQ(first.code, 0) << first.err;
  std::ifstream in((dir / "sweep" / "config.json").string());
  const auto config = nlohmann::json::parse(in);
  EXPECT_EQ(config.at("model").get<std::string>(), model.string());
  EXPECT_EQ(config.at("model_fnv1a").get<std::string>(), fnv1a_hex(model));
  EXPECT_EQ(run_cli(sweep("learned,border", "--model " + model.string())).code, 0);
  const CliRun default_model = run_cli(sweep("learned,border", ""));
  EXPECT_EQ(default_model.code, 2);
  EXPECT_NE(default_model.err.find("model"), std::string::npos) << default_model.err;
  // A folder whose trials were made with other weights under the same name: refused.
  auto other = config;
  other["model_fnv1a"] = "0000000000000000";
  { std::ofstream((dir / "sweep" / "config.json").string()) << other.dump(2) << "\n"; }
  const CliRun changed = run_cli(sweep("learned,border", "--model " + model.string()));
  EXPECT_EQ(changed.code, 2);
  EXPECT_NE(changed.err.find("model_fnv1a"), std::string::npos) << changed.err;
  EXPECT_NE(changed.err.find("use another --out"), std::string::npos) << changed.err;
  const CliRun no_reader =
      run_cli("sim sweep --planners border --tips tape --bag flat -n 1 --shard 2/3 --quiet --out " +
              (dir / "other").string() + " --model " + model.string());
  EXPECT_EQ(no_reader.code, 2);
  EXPECT_NE(no_reader.err.find("only the learned planner reads a model"), std::string::npos)
      << no_reader.err;
  EXPECT_NE(run_cli("sim trial --planner border --model " + model.string())
                .err.find("only the learned planner"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(SimCli, HelpListsTheUsersCommandsBeforeTheResearchGroup) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const CliRun top = run_cli("--help");
  ASSERT_EQ(top.code, 0) << top.err;
  const auto at = [&](const std::string& word) { return top.out.find("\n  " + word); };
  const auto lab = at("lab");
  ASSERT_NE(lab, std::string::npos) << top.out;
  for (const char* user : {"demo", "detect", "track", "sim", "bench"}) {
    ASSERT_NE(at(user), std::string::npos) << user << " not listed:\n" << top.out;
    EXPECT_LT(at(user), lab) << user << " listed after the research group:\n" << top.out;
  }
  // The research and calibration commands are under `lab`, not `sim`.
  const CliRun lab_help = run_cli("lab --help");
  ASSERT_EQ(lab_help.code, 0) << lab_help.err;
  const CliRun sim_help = run_cli("sim --help");
  for (const char* research : {"calibrate", "pinch", "realism", "choices", "aims"}) {
    EXPECT_NE(lab_help.out.find(research), std::string::npos) << research << ":\n" << lab_help.out;
    // Not a `sim` subcommand: `sim` still asks for one (exit 2), where a subcommand of that name
    // would have been given the flag and refused only the flag.
    const CliRun r = run_cli(std::string("sim ") + research + " --no-such-flag");
    EXPECT_EQ(r.code, 2) << research;
    EXPECT_NE(r.err.find("A subcommand is required"), std::string::npos)
        << research << ": " << r.err;
  }
  for (const char* user : {"trial", "sweep", "merge", "dataset", "render"})
    EXPECT_NE(sim_help.out.find(user), std::string::npos) << user << ":\n" << sim_help.out;
}

// `lab realism` compares the frames a pinch trial's planner is given: the trial's settled camera
// with the configuration's sensor noise, not the renderer's output alone. The same state rendered
// with the colour noise off, at the default 3 grey levels and at 6 differs as the noise does, and
// so does the camera noise the report measures between the state's two frames.
TEST(SimCli, RealismFramesCarryTheTrialCamerasSensorNoise) {
  if (!have_sim()) GTEST_SKIP() << "clearbag built without the simulator";
  const auto dir = clearbag::testing::cli_temp_dir("sim_realism_noise");
  clearbag::Session real;  // one plain mat-green 64x36 frame: the command needs a real side
  clearbag::RgbdFrame f;
  f.color_bgr = cv::Mat(36, 64, CV_8UC3, cv::Scalar(60, 140, 55));
  real.frames.push_back(f);
  clearbag::write_session((dir / "real").string(), real);
  std::map<std::string, double> noise_sd;  // per run: the report's mat.frame_noise_sd [grey levels]
  auto frame = [&](const std::string& name, double color_sigma) {
    const fs::path config = dir / (name + ".json");
    std::ofstream(config) << "{\"sim\": {\"look\": {\"noise_sigma\": 0.013}}, \"trial\": "
                          << "{\"sensor_noise\": {\"color_sigma\": " << color_sigma << "}}}";
    const CliRun r =
        run_cli("lab realism --n 1 --first-seed 3 --json --real " + (dir / "real").string() +
                " --cache " + (dir / "cache").string() + " --config " + config.string() +
                " --sim-frames " + (dir / name).string());
    EXPECT_EQ(r.code, 0) << r.err;
    // The camera noise between the state's two frames, as the report measures it.
    const auto j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    if (!j.is_discarded())
      noise_sd[name] = j["texture"]["64x36"]["stats"]["mat.frame_noise_sd"]["sim"];
    cv::Mat m = cv::imread((dir / name / "flat_3_0_256x144.png").string());
    cv::Mat out;
    m.convertTo(out, CV_32FC3);
    return out;
  };
  const cv::Mat quiet = frame("quiet", 0), noisy = frame("noisy", 3), noisier = frame("noisier", 6);
  ASSERT_FALSE(quiet.empty());
  ASSERT_EQ(quiet.size(), noisy.size());
  ASSERT_EQ(quiet.size(), noisier.size());
  const double d3 = cv::norm(noisy, quiet, cv::NORM_L2), d6 = cv::norm(noisier, quiet, cv::NORM_L2);
  EXPECT_GT(d3, 0) << "the default sensor noise is in the frames";
  // The noise added to one render scales with its sigma (rounding to grey levels aside).
  EXPECT_NEAR(d6 / d3, 2.0, 0.3);
  EXPECT_TRUE(cv::norm(frame("noisy_again", 3), noisy, cv::NORM_INF) == 0)
      << "a state's frame is a function of its seed";
  // The noise between the frames is the cameras': a 64x36 pixel averages 2 x 2 full-frame pixels,
  // so it keeps half the standard deviation of the renderer's luma noise (FilmLook::noise_sigma of
  // 255 grey levels) and of the sensor's per-channel noise seen in grey (BT.601: 0.669 of it).
  ASSERT_EQ(noise_sd.size(), 4u);
  const double render_sd = 0.5 * 0.013 * 255;  // the configs' noise_sigma
  auto expected = [&](double color_sigma) {
    return std::hypot(render_sd, 0.5 * 0.669 * color_sigma);
  };
  EXPECT_NEAR(noise_sd["quiet"], expected(0), 0.2 * expected(0));
  EXPECT_NEAR(noise_sd["noisier"], expected(6), 0.2 * expected(6));
  EXPECT_GT(noise_sd["noisier"], noise_sd["noisy"]);
  EXPECT_GT(noise_sd["noisy"], noise_sd["quiet"]);
  EXPECT_EQ(noise_sd["noisy_again"], noise_sd["noisy"]);
  fs::remove_all(dir);
}

// Networks: they can learn (overfit 10 frames), save/load round trip, bad model files, config.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/learn/evaluate.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/learn/trainer.hpp"
#include "common/test_util.hpp"
#include "synthetic.hpp"

using namespace clearbag;
using namespace clearbag::learn;
namespace fs = std::filesystem;
using test::input_error;

namespace {
LearnConfig overfit_config(Architecture a, int epochs) {
  LearnConfig c;
  c.architecture = a;
  c.epochs = epochs;
  c.batch_size = 10;
  c.augment = false;
  c.weight_decay = 0;
  c.learning_rate = 3e-3;
  c.seed = 5;
  // These tests check what the net itself learned, so its own angle head decodes the angle (the
  // edge-tangent angle, the planner's default, is a decoding choice with tests of its own).
  c.angle_source = AngleSource::kNet;
  return c;
}
// One heatmap net overfitted on 10 synthetic frames, shared by the tests that need a trained one.
struct Overfitted {
  LabelledSet set = synth::synthetic_set(10, 22);
  TrainResult result = train_model(set, {}, overfit_config(Architecture::kHeatmap, 80));
};
Overfitted& overfitted_heatmap() {
  static Overfitted o;
  return o;
}
}  // namespace

TEST(LearnModel, PaperNetOverfitsTenFrames) {
  const auto set = synth::synthetic_set(10, 21);
  ModelInfo info;
  info.architecture = Architecture::kPaper;
  info.stats = compute_norm_stats(set.frames);
  GraspModel untrained(info);
  const double before = evaluate_loss(untrained, set);
  auto r = train_model(set, {}, overfit_config(Architecture::kPaper, 150));
  const double after = evaluate_loss(r.model, set);
  // L1 on (x/64, y/36, θ/180): 0.05 is about 2 px and 9°; it reaches 0.033, the same alone and
  // after any other tests (the synthetic frames draw from their own seeded RNG, not OpenCV's
  // global one).
  EXPECT_LT(after, 0.05) << "before " << before;
  EXPECT_LT(after, 0.2 * before);
}

TEST(LearnModel, HeatmapNetOverfitsTenFramesAndFindsTheLabels) {
  auto& [set, r] = overfitted_heatmap();
  const double after = evaluate_loss(r.model, set);
  EXPECT_LT(after, 0.6) << "KL + angle loss after training";
  EXPECT_LT(after, 0.25 * r.curve.front().train_loss);
  const auto m = compute_metrics(predict_set(r.model, set), set.labels, true);
  EXPECT_GE(m.hit_rate, 0.8) << "mean " << m.mean_px << " px, " << m.mean_angle_deg << " deg";
}

TEST(LearnModel, CoverageRankingFindsTheLabelsWithScoresThatAddUpToAtMostOne) {
  auto& [set, r] = overfitted_heatmap();
  const LearnConfig trained = r.model.info().config;
  r.model.mutable_info().config.rank = PeakRanking::kCoverage;
  const auto pred = predict_set(r.model, set);
  r.model.mutable_info().config = trained;
  const auto m = compute_metrics(pred, set.labels, true);
  EXPECT_GE(m.hit_rate, 0.8) << "mean " << m.mean_px << " px, " << m.mean_angle_deg << " deg";
  for (const auto& props : pred) {
    ASSERT_FALSE(props.empty());
    EXPECT_LE(int(props.size()), trained.top_k);
    double total = 0;
    for (std::size_t k = 0; k < props.size(); ++k) {
      total += *props[k].score;
      if (k) EXPECT_LE(*props[k].score, *props[k - 1].score);  // greedy gains only shrink
    }
    EXPECT_LE(total, 1.0 + 1e-6);  // disjoint shares of one probability map
  }
}

TEST(LearnModel, TrainingIsDeterministicForASeed) {
  const auto set = synth::synthetic_set(12, 3);
  LearnConfig c = overfit_config(Architecture::kHeatmap, 2);
  c.augment = true;
  const auto a = train_model(set, set, c), b = train_model(set, set, c);
  ASSERT_EQ(a.curve.size(), 2u);
  EXPECT_EQ(a.curve[1].train_loss, b.curve[1].train_loss);
  EXPECT_EQ(a.curve[1].val_loss, b.curve[1].val_loss);
}

TEST(LearnModel, SaveLoadRoundTripGivesIdenticalOutputs) {
  const auto d = test::temp_dir("learn_model_rt");
  const auto set = synth::synthetic_set(6, 4);
  for (int variant = 0; variant < 3; ++variant) {
    const Architecture a = variant == 0 ? Architecture::kPaper : Architecture::kHeatmap;
    LearnConfig c = overfit_config(a, 2);
    c.coord_channels = variant != 2;  // the heatmap net with and without coordinate channels
    auto r = train_model(set, set, c);
    r.model.mutable_info().data_dir = "somewhere";
    const std::string path =
        (d / (architecture_name(a) + std::to_string(variant) + ".cbm")).string();
    r.model.save(path);
    auto back = GraspModel::load(path);
    EXPECT_EQ(back.info().architecture, a);
    EXPECT_EQ(back.info().data_dir, "somewhere");
    EXPECT_EQ(back.info().config.coord_channels, c.coord_channels);
    EXPECT_EQ(back.info().stats.mean_rgb, r.model.info().stats.mean_rgb);
    EXPECT_EQ(back.info().best_epoch, r.model.info().best_epoch);
    EXPECT_EQ(back.parameter_count(), r.model.parameter_count());
    const auto p = predict_set(r.model, set), q = predict_set(back, set);
    ASSERT_EQ(p.size(), q.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(p[i].size(), q[i].size());
      for (std::size_t j = 0; j < p[i].size(); ++j) {
        EXPECT_EQ(p[i][j].uv_px, q[i][j].uv_px);
        EXPECT_EQ(p[i][j].theta_image_rad, q[i][j].theta_image_rad);
        EXPECT_EQ(p[i][j].score, q[i][j].score);
      }
    }
  }
}

TEST(LearnModel, EnsembleAveragesItsNetsAndRoundTripsThroughAVersion2File) {
  const auto d = test::temp_dir("learn_model_ensemble");
  const auto set = synth::synthetic_set(6, 4);
  LearnConfig c = overfit_config(Architecture::kHeatmap, 2);
  auto a = train_model(set, set, c);
  c.seed = 6;
  auto b = train_model(set, set, c);
  const auto single = predict_set(a.model, set);
  a.model.add_member(std::move(b.model));
  EXPECT_EQ(a.model.ensemble_size(), 2);
  EXPECT_EQ(a.model.info().ensemble_seeds, std::vector<unsigned>{6u});
  const auto p = predict_set(a.model, set);
  bool differs = false;  // the second net changes the averaged map
  for (std::size_t i = 0; i < p.size(); ++i) differs |= p[i][0].score != single[i][0].score;
  EXPECT_TRUE(differs);
  const std::string path = (d / "ensemble.cbm").string();
  a.model.save(path);
  {
    std::ifstream in(path, std::ios::binary);
    char head[12];
    in.read(head, 12);
    EXPECT_EQ(head[8], 2);  // format version 2; one net stays version 1
  }
  auto back = GraspModel::load(path);
  EXPECT_EQ(back.ensemble_size(), 2);
  EXPECT_EQ(back.parameter_count(), a.model.parameter_count());
  const auto q = predict_set(back, set);
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p[i].size(), q[i].size());
    for (std::size_t j = 0; j < p[i].size(); ++j) {
      EXPECT_EQ(p[i][j].uv_px, q[i][j].uv_px);
      EXPECT_EQ(p[i][j].score, q[i][j].score);
    }
  }
  // Only heatmap nets with the same normalisation form an ensemble.
  auto paper = train_model(set, set, overfit_config(Architecture::kPaper, 1));
  EXPECT_THROW(back.add_member(std::move(paper.model)), InputError);
  auto other =
      train_model(synth::synthetic_set(6, 9), {}, overfit_config(Architecture::kHeatmap, 1));
  EXPECT_THROW(back.add_member(std::move(other.model)), InputError);
}

TEST(LearnModel, CorruptOrWrongModelFilesFailNamingTheFile) {
  const auto d = test::temp_dir("learn_model_bad");
  const std::string good = (d / "good.cbm").string();
  GraspModel(ModelInfo{}).save(good);
  std::ifstream in(good, std::ios::binary);
  const std::string blob((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& bytes) {
    const std::string p = (d / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  };
  const std::string missing = (d / "missing.cbm").string();
  auto msg = input_error([&] { GraspModel::load(missing); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;

  const std::string trunc = write("trunc.cbm", blob.substr(0, blob.size() / 2));
  msg = input_error([&] { GraspModel::load(trunc); });
  EXPECT_NE(msg.find(trunc), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;

  std::string flipped = blob;
  flipped[blob.size() - 100] ^= 0x5a;
  const std::string corrupt = write("corrupt.cbm", flipped);
  msg = input_error([&] { GraspModel::load(corrupt); });
  EXPECT_NE(msg.find(corrupt), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt"), std::string::npos) << msg;

  const std::string png = write("image.png", "\x89PNG\r\n\x1a\n and then some");
  msg = input_error([&] { GraspModel::load(png); });
  EXPECT_NE(msg.find("not a clearbag model"), std::string::npos) << msg;

  std::string v3 = blob;
  v3[8] = 3;
  const std::string version = write("v3.cbm", v3);
  msg = input_error([&] { GraspModel::load(version); });
  EXPECT_NE(msg.find("version 3"), std::string::npos) << msg;
  // A one-net file relabelled as version 2 lacks the ensemble's seeds.
  std::string v2 = blob;
  v2[8] = 2;
  msg = input_error([&] { GraspModel::load(write("v2.cbm", v2)); });
  EXPECT_NE(msg.find("ensemble_seeds"), std::string::npos) << msg;

  msg = input_error([&] { make_learned_planner(trunc); });
  EXPECT_NE(msg.find(trunc), std::string::npos) << msg;
}

TEST(LearnModel, ConfigValidateNamesTheField) {
  LearnConfig c;
  c.batch_size = 0;
  {
    const std::string msg = clearbag::test::config_error([&] { c.validate(); });
    EXPECT_NE(msg.find("batch_size"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
  c = LearnConfig{};
  c.heatmap_sigma_px = std::nan("");
  EXPECT_THROW(c.validate(), ConfigError);
  EXPECT_THROW(parse_architecture("resnet"), InputError);
  EXPECT_EQ(parse_architecture("paper"), Architecture::kPaper);
}

TEST(LearnConfig, DefaultsAreTheCrossValidatedConfigurationTheDocsName) {
  // docs/learn.md ("Defaults"): what `clearbag train` with no model flags and training at first
  // use build, the configuration of the leave-one-session-out runs.
  const LearnConfig c;
  EXPECT_EQ(c.architecture, Architecture::kHeatmap);
  EXPECT_FALSE(c.coord_channels);
  EXPECT_EQ(c.heatmap_sigma_px, 3.0);
  EXPECT_EQ(c.effective_epochs(), 20);
  EXPECT_EQ(c.effective_learning_rate(), 1e-3);
  EXPECT_TRUE(c.augment);
  EXPECT_TRUE(c.augment_flips);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.angle_source, AngleSource::kEdge);
  EXPECT_EQ(c.rank, PeakRanking::kCoverage);
  EXPECT_EQ(c.peak_min_distance_px, 3.0);
  EXPECT_TRUE(c.test_time_flips);
  EXPECT_EQ(c.snap_to_edge_px, 0.0);
  LearnConfig paper = c;
  paper.architecture = Architecture::kPaper;
  EXPECT_EQ(paper.effective_epochs(), 50);  // as in the paper
}

TEST(LearnedPlanner, FullFrameProposalsComeBackInFullFramePixels) {
  const auto d = test::temp_dir("learn_planner");
  auto& [set, r] = overfitted_heatmap();
  const std::string path = (d / "m.cbm").string();
  // This test checks the mapping to full-frame pixels: decode with sub-pixel peaks (hit mass, no
  // flips), whose angle on these training frames is within the 20 degree bound; the default
  // decoding (coverage: whole pixels) has its own tests.
  GraspModel copy = GraspModel::load((r.model.save(path), path));
  copy.mutable_info().config.rank = PeakRanking::kHitMass;
  copy.mutable_info().config.test_time_flips = false;
  copy.save(path);
  auto planner = make_learned_planner(path);
  EXPECT_EQ(planner->name(), "learned");
  for (int i = 0; i < 3; ++i) {
    // The 64x36 frame enlarged 10x into the centre quarter of a 1280x720 frame.
    RgbdFrame full;
    full.color_bgr = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(60, 140, 60));
    full.depth_m = cv::Mat(720, 1280, CV_32FC1, cv::Scalar(0.f));
    cv::Mat big, big_d;
    cv::resize(set.frames[i].color_bgr, big, cv::Size(640, 360), 0, 0, cv::INTER_NEAREST);
    cv::resize(set.frames[i].depth_m, big_d, cv::Size(640, 360), 0, 0, cv::INTER_NEAREST);
    big.copyTo(full.color_bgr(cv::Rect(320, 180, 640, 360)));
    big_d.copyTo(full.depth_m(cv::Rect(320, 180, 640, 360)));
    full.stamp_s = 4.5;
    const PlanResult res = planner->plan(full);
    ASSERT_TRUE(res.found());
    const auto& best = res.best();
    // Label (u, v) at 64x36 is full-frame pixel (320 + 10 u + 4.5, 180 + 10 v + 4.5).
    const GraspLabel& l = set.labels[i];
    EXPECT_LT(
        std::hypot(best.uv_px.x() - (324.5 + 10 * l.u_px), best.uv_px.y() - (184.5 + 10 * l.v_px)),
        30.0);
    EXPECT_LT(angle_error_deg(best.theta_image_rad, l), 20.0);
    EXPECT_EQ(best.stamp_s, 4.5);
    ASSERT_TRUE(best.score.has_value());
    for (std::size_t j = 1; j < res.proposals.size(); ++j)
      EXPECT_LE(*res.proposals[j].score, *res.proposals[j - 1].score);
  }
  RgbdFrame empty;
  EXPECT_THROW(planner->plan(empty), InputError);
}

// White-box checks of the inference kernels in src/learn/nets.cpp against the plain references.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "clearbag/learn/model.hpp"
#include "nets.hpp"
#include "synthetic.hpp"

namespace clearbag::learn {
namespace {

// An untrained heatmap net (weights from the seed) in eval mode.
std::shared_ptr<detail::GraspNet> heatmap_net(unsigned seed) {
  torch::manual_seed(seed);
  LearnConfig c;
  c.architecture = Architecture::kHeatmap;
  auto net = detail::make_net(c);
  net->eval();
  return net;
}

// Two frames of input with a structure (a ramp plus noise), so that maps are not flat.
torch::Tensor input_batch() {
  torch::manual_seed(5);
  auto x = torch::randn({2, kInputChannels, kNetHeight, kNetWidth});
  x += torch::linspace(-2, 2, kNetWidth).view({1, 1, 1, kNetWidth});
  return x;
}

// Largest difference of the probability maps (softmax of channel 0 over the pixels) and of the
// angle channels of two heatmap outputs.
std::pair<double, double> max_differences(const torch::Tensor& a, const torch::Tensor& b) {
  const auto pa = torch::softmax(a.select(1, 0).flatten(1), 1);
  const auto pb = torch::softmax(b.select(1, 0).flatten(1), 1);
  return {(pa - pb).abs().max().item<double>(),
          (a.slice(1, 1, 3) - b.slice(1, 1, 3)).abs().max().item<double>()};
}

TEST(InferenceLayout, ChannelsLastForwardEqualsTheNchwForward) {
  auto net = heatmap_net(3);
  const auto x = input_batch();
  // The training branch (grad mode: tanh + cat, NCHW) as the reference.
  const auto training_branch = net->forward(x).detach();
  c10::InferenceMode inference;
  const auto nchw = net->forward(x);
  const auto cl = net->forward(detail::to_inference_layout(x));
  ASSERT_EQ(cl.sizes(), training_branch.sizes());
  EXPECT_LT((nchw - training_branch).abs().max().item<double>(), 1e-5);
  EXPECT_LT((cl - training_branch).abs().max().item<double>(), 1e-5);
  // The angle channels are within tanh's range, the logits are not squashed.
  EXPECT_LE(cl.slice(1, 1, 3).abs().max().item<double>(), 1.0);
  EXPECT_GT(cl.select(1, 0).abs().max().item<double>(), 1.0);
}

TEST(TestTimeFlips, BatchedPathEqualsThePerFlipReference) {
  c10::InferenceMode inference;
  auto net = heatmap_net(4);
  const auto x = input_batch();
  const auto fast = detail::forward_with_flips(*net, x);
  const auto ref = detail::forward_with_flips_reference(*net, x);
  ASSERT_EQ(fast.sizes(), ref.sizes());
  const auto [dp, da] = max_differences(fast, ref);
  EXPECT_LT(dp, 1e-5);
  EXPECT_LT(da, 1e-5);
  // And the average differs from the plain forward pass (so the comparison can fail).
  const auto [dp0, da0] = max_differences(net->forward(x), ref);
  EXPECT_GT(dp0 + da0, 1e-3);
  // The frames stay apart: the second frame's average is not the first's.
  const auto [dp1, da1] = max_differences(fast.slice(0, 0, 1), fast.slice(0, 1, 2));
  EXPECT_GT(dp1 + da1, 1e-3);
}

// A heatmap output (1 frame) whose probability map is Gaussian blobs (centre u, v, sigma, weight)
// and whose angle channels say 0 rad everywhere.
torch::Tensor blob_output(const std::vector<std::array<double, 4>>& blobs) {
  auto o = torch::zeros({1, 3, kNetHeight, kNetWidth});
  auto a = o.accessor<float, 4>();
  for (int v = 0; v < kNetHeight; ++v)
    for (int u = 0; u < kNetWidth; ++u) {
      double p = 1e-9;
      for (const auto& b : blobs)
        p += b[3] *
             std::exp(-((u - b[0]) * (u - b[0]) + (v - b[1]) * (v - b[1])) / (2 * b[2] * b[2]));
      a[0][0][v][u] = float(std::log(p));
      a[0][1][v][u] = 1.0f;  // cos 2θ
    }
  return o;
}

LearnConfig hedged(double temperature, double confidence) {
  LearnConfig c;
  c.rank = PeakRanking::kCoverage;
  c.hedge_temperature = temperature;
  c.hedge_confidence = confidence;
  return c;
}

TEST(HedgedBest, DiffuseMapStartsWithTheGeometricMedianAndKeepsTheModesAfterIt) {
  // Two equal blobs 40 px apart: the first coverage pick holds about 0.3 of the mass.
  const auto out = blob_output({{{10, 18, 3, 1}}, {{50, 18, 3, 1}}});
  const auto modes = detail::decode(Architecture::kHeatmap, out, hedged(0, 0))[0];
  ASSERT_GE(modes.size(), 2u);
  EXPECT_LT(modes[0].score, 0.4);
  const auto h = detail::decode(Architecture::kHeatmap, out, hedged(1, 0.4))[0];
  ASSERT_EQ(h.size(), modes.size());
  // Between the two blobs (anywhere on the segment is a median of two equal masses), far from
  // both modes; the modes follow in their order.
  EXPECT_GT(h[0].uv_px.x(), 14);
  EXPECT_LT(h[0].uv_px.x(), 46);
  EXPECT_NEAR(h[0].uv_px.y(), 18, 0.5);
  for (std::size_t k = 1; k < h.size(); ++k) EXPECT_EQ(h[k].uv_px, modes[k - 1].uv_px);
  // Below the first pick's score nothing changes.
  const auto kept = detail::decode(Architecture::kHeatmap, out, hedged(1, 0.2))[0];
  ASSERT_EQ(kept.size(), modes.size());
  for (std::size_t k = 0; k < kept.size(); ++k) EXPECT_EQ(kept[k].uv_px, modes[k].uv_px);
}

TEST(HedgedBest, ConfidentMapKeepsItsModeUnlessAlwaysHedged) {
  const auto out = blob_output({{{20, 10, 2, 1}}});
  const auto modes = detail::decode(Architecture::kHeatmap, out, hedged(0, 0))[0];
  EXPECT_GT(modes[0].score, 0.6);
  const auto h = detail::decode(Architecture::kHeatmap, out, hedged(1, 0.4))[0];
  EXPECT_EQ(h[0].uv_px, modes[0].uv_px);
  // Always (confidence > 1): the median of one blob is its centre.
  const auto a = detail::decode(Architecture::kHeatmap, out, hedged(1, 2))[0];
  EXPECT_NEAR(a[0].uv_px.x(), 20, 0.1);
  EXPECT_NEAR(a[0].uv_px.y(), 10, 0.1);
  EXPECT_NEAR(a[0].theta_image_rad, 0, 1e-6);
}

TEST(HedgedBest, TemperatureMovesTheMedianFromTheHeavierModeTowardTheFrameCentre) {
  // 70 % / 30 % blobs: at T = 1 the median sits in the heavier one (pulled a little toward the
  // other, 1.4 px); a hot map (T = 100) is
  // nearly uniform, so its median is near the frame's centre (31.5, 17.5).
  const auto out = blob_output({{{8, 8, 2, 0.7}}, {{56, 28, 2, 0.3}}});
  const auto t1 = detail::decode(Architecture::kHeatmap, out, hedged(1, 2))[0][0];
  EXPECT_LT((t1.uv_px - Eigen::Vector2d(8, 8)).norm(), 2.0);
  const auto t100 = detail::decode(Architecture::kHeatmap, out, hedged(100, 2))[0][0];
  EXPECT_LT((t100.uv_px - Eigen::Vector2d(31.5, 17.5)).norm(), 3.0);
  const auto t2 = detail::decode(Architecture::kHeatmap, out, hedged(2, 2))[0][0];
  const double d1 = (t1.uv_px - Eigen::Vector2d(8, 8)).norm();
  const double d2 = (t2.uv_px - Eigen::Vector2d(8, 8)).norm();
  EXPECT_GE(d2, d1);
}

TEST(HedgedBest, SettingsRoundTripThroughTheModelFileAndBadOnesAreNamed) {
  ModelInfo info;
  info.config.hedge_temperature = 2;
  info.config.hedge_confidence = 0.3;
  GraspModel m(info);
  const auto path = std::filesystem::temp_directory_path() /
                    ("clearbag_hedge_" + std::to_string(::getpid()) + ".cbm");
  m.save(path.string());
  const auto back = GraspModel::load(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(back.info().config.hedge_temperature, 2);
  EXPECT_EQ(back.info().config.hedge_confidence, 0.3);
  LearnConfig bad;
  bad.hedge_temperature = -1;
  try {
    bad.validate();
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("hedge_temperature"), std::string::npos);
  }
}

TEST(HedgedBest, ShrinkMovesOnlyTheHedgedPointTowardTheTrainingMean) {
  ModelInfo info;
  info.train_label_mean = {10.0, 30.0, 0.0};
  info.config.angle_source = AngleSource::kNet;
  info.config.hedge_temperature = 1;
  info.config.hedge_confidence = 2;  // always
  const NetFrame frame = synth::synthetic_set(1, 9).frames[0];
  GraspModel m(info);
  const auto plain = m.predict(frame);
  m.mutable_info().config.hedge_shrink = 0.5;
  const auto half = m.predict(frame);
  m.mutable_info().config.hedge_shrink = 1;
  const auto full = m.predict(frame);
  ASSERT_EQ(half.size(), plain.size());
  const Eigen::Vector2d mean(10, 30);
  EXPECT_LT((half[0].uv_px - 0.5 * (plain[0].uv_px + mean)).norm(), 1e-9);
  EXPECT_LT((full[0].uv_px - mean).norm(), 1e-9);
  for (std::size_t k = 1; k < plain.size(); ++k) EXPECT_EQ(half[k].uv_px, plain[k].uv_px);
  // Unhedged (confidence 0: the first proposal is never below it), nothing moves.
  m.mutable_info().config.hedge_confidence = 0;
  const auto modes = m.predict(frame);
  m.mutable_info().config.hedge_shrink = 0;
  EXPECT_EQ(m.predict(frame)[0].uv_px, modes[0].uv_px);
}

}  // namespace
}  // namespace clearbag::learn

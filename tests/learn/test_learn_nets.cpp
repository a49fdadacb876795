// White-box checks of the inference kernels in src/learn/nets.cpp against the plain references.
#include <gtest/gtest.h>

#include "clearbag/learn/model.hpp"
#include "nets.hpp"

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

}  // namespace
}  // namespace clearbag::learn

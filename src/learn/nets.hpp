#pragma once
// Private to clearbag_learn: the LibTorch networks, their losses and output decoding.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "clearbag/core/grasp.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/config.hpp"
#include "clearbag/learn/preprocess.hpp"

namespace clearbag::learn::detail {

/// A grasp network: (N, kInputChannels, 36, 64) in, architecture-specific tensor out.
struct GraspNet : torch::nn::Module {
  virtual torch::Tensor forward(const torch::Tensor& x) = 0;
};

/// GraspNetSmall (paper section II-C-2): two conv branches (colour 3x36x64, depth 1x36x64) of
/// conv3x3(16)-ReLU-maxpool2-conv3x3(32)-ReLU-maxpool2-flatten(4608)-fc100-ReLU-fc50-ReLU, the two
/// 50-vectors added, then an xy head fc50-ReLU-fc25-ReLU-fc2 and a theta head
/// fc50-ReLU-fc25-ReLU-fc1. Output (N, 3): x / 64, y / 36, theta / 180 degrees.
struct PaperNet : GraspNet {
  PaperNet();
  torch::Tensor forward(const torch::Tensor& x) override;
  torch::nn::Conv2d rgb_c1{nullptr}, rgb_c2{nullptr}, d_c1{nullptr}, d_c2{nullptr};
  torch::nn::Linear rgb_f1{nullptr}, rgb_f2{nullptr}, d_f1{nullptr}, d_f2{nullptr};
  torch::nn::Linear xy1{nullptr}, xy2{nullptr}, xy3{nullptr}, th1{nullptr}, th2{nullptr},
      th3{nullptr};
};

/// clearbag's fully convolutional net: a small encoder-decoder with additive skips and two
/// coordinate channels. Output (N, 3, 36, 64): grasp-quality logit, cos 2θ, sin 2θ (tanh).
struct HeatmapNet : GraspNet {
  explicit HeatmapNet(bool coord_channels = true);
  torch::Tensor forward(const torch::Tensor& x) override;
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr}, r4{nullptr}, c5{nullptr},
      r5{nullptr}, head{nullptr};
  torch::Tensor coords;  // (1, 2, 36, 64) buffer: u and v scaled to [-1, 1]
  bool use_coords = true;
};

std::shared_ptr<GraspNet> make_net(const LearnConfig& config);

/// Stacks network inputs (make_input_chw) into (N, C, H, W).
torch::Tensor make_batch_input(const std::vector<NetFrame>& frames, const NormStats& stats);

/// The architecture's loss of `output` against labels (pixels at 64x36, degrees).
/// paper: L1 on (x / 64, y / 36, theta / 180). heatmap: KL divergence of the softmax over pixels
/// from a normalised Gaussian at the label, plus the squared error of (cos 2θ, sin 2θ) weighted by
/// the unnormalised Gaussian.
torch::Tensor loss(Architecture a, const torch::Tensor& output,
                   const std::vector<GraspLabel>& labels, const LearnConfig& config);

/// `x` (N, C, H, W) in the memory layout inference runs the heatmap net in: channels-last
/// (physically N, H, W, C), which oneDNN's convolutions take without reordering their input and
/// output (about 25 % less time for the batch of four of forward_with_flips, one thread). The
/// values are those of the NCHW forward pass to float rounding (about 1e-7; training keeps NCHW).
torch::Tensor to_inference_layout(const torch::Tensor& x);

/// The heatmap net's output averaged over the frame, its horizontal and vertical mirror images and
/// its half turn, each mapped back to the frame (sin 2θ changes sign under one mirror): channel 0
/// holds the log of the mean of the four probability maps (so decode's softmax recovers that mean),
/// channels 1-2 the mean (cos 2θ, sin 2θ). One forward pass over a 4N batch.
/// Runs in the inference layout (to_inference_layout); the input batch and the mapping back are
/// plain loops, not tensor ops.
torch::Tensor forward_with_flips(GraspNet& net, const torch::Tensor& x);

/// The same average computed the plain way, for tests: each flipped frame through the net on its
/// own in NCHW, flipped back with tensor ops, averaged by average_heatmap_outputs.
torch::Tensor forward_with_flips_reference(GraspNet& net, const torch::Tensor& x);

/// Heatmap outputs of the same frames (each (N, 3, H, W) in the frames' own coordinates) averaged:
/// channel 0 the log of the mean of their probability maps (softmax over the pixels), channels 1-2
/// the mean (cos 2θ, sin 2θ). One output is returned as it is.
torch::Tensor average_heatmap_outputs(const std::vector<torch::Tensor>& outputs);

/// PeakRanking::kCoverage for one frame: greedy_coverage_px of `prob` (H x W, row-major) with the
/// hit radius (4 px), at most `k`; score = the newly covered mass, angle = the probability-weighted
/// (cos2, sin2) over the pick's 3x3 window.
std::vector<GraspProposal> coverage_proposals(const float* prob, const float* cos2,
                                              const float* sin2, int k);

/// Ranked proposals (pixels at 64x36) per frame from the network output.
/// `hedged`, when given, receives per frame whether its first proposal is a hedged point
/// (LearnConfig::hedge_temperature).
std::vector<std::vector<GraspProposal>> decode(Architecture a, const torch::Tensor& output,
                                               const LearnConfig& config,
                                               std::vector<bool>* hedged = nullptr);

}  // namespace clearbag::learn::detail

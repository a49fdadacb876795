#include "nets.hpp"

#include <algorithm>
#include <cmath>

#include "clearbag/core/angles.hpp"
#include "clearbag/learn/metrics.hpp"

namespace clearbag::learn::detail {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {
constexpr double kHitRadiusPx = 4.0;  // as metrics' kHitPositionPx
constexpr int kMaxCandidates = 20;    // peaks considered per frame

nn::Conv2d conv3(int in, int out, int dilation = 1) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, 3).padding(dilation).dilation(dilation));
}
nn::Conv2d conv1(int in, int out) { return nn::Conv2d(nn::Conv2dOptions(in, out, 1)); }

// A fully connected layer. For one frame, addmv (BLAS gemv) instead of Linear's addmm: the same
// numbers, but several times faster for a 4608 x 100 layer with OpenBLAS (0.035 vs 0.22 ms).
torch::Tensor fc(nn::Linear& l, const torch::Tensor& x) {
  if (x.size(0) == 1) return torch::addmv(l->bias, l->weight, x[0]).unsqueeze(0);
  return l(x);
}

// 2x2 max pooling with stride 2 (even height and width) as two elementwise maxima over a view:
// the same values as max_pool2d (a maximum of maxima), but LibTorch 1.13's CPU max_pool2d takes
// about 70 us for a 16x36x64 map on one core, this about 8 us. A channels-last map (inference,
// see to_inference_layout) is pooled over its (N, H, W, C) view and stays channels-last.
torch::Tensor max_pool2(const torch::Tensor& x) {
  const auto n = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  if (!x.is_contiguous() && x.is_contiguous(at::MemoryFormat::ChannelsLast)) {
    const auto rows = x.permute({0, 2, 3, 1}).view({n, h / 2, 2, w, c});
    const auto r = torch::maximum(rows.select(2, 0), rows.select(2, 1));  // (n, h/2, w, c)
    const auto cols = r.view({n, h / 2, w / 2, 2, c});
    return torch::maximum(cols.select(3, 0), cols.select(3, 1)).permute({0, 3, 1, 2});
  }
  const auto rows = x.reshape({n, c, h / 2, 2, w});
  const auto r = torch::maximum(rows.select(3, 0), rows.select(3, 1));  // (n, c, h/2, w)
  const auto cols = r.view({n, c, h / 2, w / 2, 2});
  return torch::maximum(cols.select(4, 0), cols.select(4, 1));
}
}  // namespace

std::vector<GraspProposal> coverage_proposals(const float* prob, const float* cos2,
                                              const float* sin2, int k) {
  constexpr int W = kNetWidth, H = kNetHeight;
  std::vector<GraspProposal> out;
  for (const CoveragePick& c : greedy_coverage_px(prob, W, H, k, kHitRadiusPx)) {
    GraspProposal p;
    p.uv_px = c.uv_px;
    p.score = c.mass;
    // Angle: the probability-weighted (cos 2θ, sin 2θ) over the 3x3 window, as for peaks.
    const int u = int(c.uv_px.x()), v = int(c.uv_px.y());
    double sc = 0, ss = 0;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const int q = vv * W + uu;
        sc += prob[q] * cos2[q];
        ss += prob[q] * sin2[q];
      }
    p.theta_image_rad = wrap_half_turn(0.5 * std::atan2(ss, sc));
    out.push_back(p);
  }
  return out;
}

namespace {
// The geometric median of the tempered map p^(1 / temperature) (renormalised) as a proposal:
// the point of least expected distance to the grasp under that belief. Angle: the
// probability-weighted mean of (cos 2θ, sin 2θ) of the map within the hit radius of it; score:
// the map's probability within the hit radius.
GraspProposal median_proposal(const float* prob, const float* cos2, const float* sin2,
                              double temperature) {
  constexpr int W = kNetWidth, H = kNetHeight;
  Eigen::Vector2d med;
  if (temperature == 1.0) {
    med = geometric_median_px(prob, W, H);
  } else {
    std::vector<float> t(std::size_t(W) * H);
    float mx = 0;
    for (int q = 0; q < W * H; ++q) mx = std::max(mx, prob[q]);
    const double e = 1.0 / temperature;
    for (int q = 0; q < W * H; ++q) t[q] = mx > 0 ? float(std::pow(prob[q] / mx, e)) : 1.0f;
    med = geometric_median_px(t.data(), W, H);
  }
  const double mu = med.x(), mv = med.y(), r2 = kHitRadiusPx * kHitRadiusPx;
  GraspProposal m;
  m.uv_px = med;
  double sc = 0, ss = 0, mass = 0;
  for (int vv = 0; vv < H; ++vv)
    for (int uu = 0; uu < W; ++uu) {
      const double d2 = (uu - mu) * (uu - mu) + (vv - mv) * (vv - mv);
      if (d2 >= r2) continue;
      const int q = vv * W + uu;
      mass += prob[q];
      sc += prob[q] * cos2[q];
      ss += prob[q] * sin2[q];
    }
  m.theta_image_rad = wrap_half_turn(0.5 * std::atan2(ss, sc));
  m.score = mass;
  return m;
}

// LearnConfig::hedge_temperature / hedge_confidence: the tempered map's geometric median first
// when the first proposal's score is below the confidence.
bool hedge_best(std::vector<GraspProposal>& proposals, const float* prob, const float* cos2,
                const float* sin2, const LearnConfig& config) {
  if (!(config.hedge_temperature > 0)) return false;
  if (!proposals.empty() && proposals.front().score.value_or(0.0) >= config.hedge_confidence)
    return false;
  proposals.insert(proposals.begin(), median_proposal(prob, cos2, sin2, config.hedge_temperature));
  if (int(proposals.size()) > config.top_k) proposals.resize(config.top_k);
  return true;
}
}  // namespace

PaperNet::PaperNet() {
  rgb_c1 = register_module("rgb_c1", conv3(3, 16));
  rgb_c2 = register_module("rgb_c2", conv3(16, 32));
  rgb_f1 = register_module("rgb_f1", nn::Linear(4608, 100));
  rgb_f2 = register_module("rgb_f2", nn::Linear(100, 50));
  d_c1 = register_module("d_c1", conv3(1, 16));
  d_c2 = register_module("d_c2", conv3(16, 32));
  d_f1 = register_module("d_f1", nn::Linear(4608, 100));
  d_f2 = register_module("d_f2", nn::Linear(100, 50));
  xy1 = register_module("xy1", nn::Linear(50, 50));
  xy2 = register_module("xy2", nn::Linear(50, 25));
  xy3 = register_module("xy3", nn::Linear(25, 2));
  th1 = register_module("th1", nn::Linear(50, 50));
  th2 = register_module("th2", nn::Linear(50, 25));
  th3 = register_module("th3", nn::Linear(25, 1));
}

torch::Tensor PaperNet::forward(const torch::Tensor& x) {
  auto branch = [](torch::Tensor t, nn::Conv2d& c1, nn::Conv2d& c2, nn::Linear& f1,
                   nn::Linear& f2) {
    // relu(max_pool(x)) == max_pool(relu(x)): the ReLU runs on the smaller map.
    t = torch::relu(max_pool2(c1(t)));
    t = torch::relu(max_pool2(c2(t)));
    t = t.flatten(1);
    return torch::relu(fc(f2, torch::relu(fc(f1, t))));
  };
  // The paper feeds colour and depth to separate branches; the validity channel is not an input
  // of this architecture (missing depth is 0 = the mean after normalisation).
  const auto rgb = x.slice(1, 0, 3), depth = x.slice(1, 3, 4);
  const auto e =
      branch(rgb, rgb_c1, rgb_c2, rgb_f1, rgb_f2) + branch(depth, d_c1, d_c2, d_f1, d_f2);
  const auto xy = fc(xy3, torch::relu(fc(xy2, torch::relu(fc(xy1, e)))));
  const auto th = fc(th3, torch::relu(fc(th2, torch::relu(fc(th1, e)))));
  return torch::cat({xy, th}, 1);
}

HeatmapNet::HeatmapNet(bool coord_channels) : use_coords(coord_channels) {
  c1 = register_module("c1", conv3(kInputChannels + (use_coords ? 2 : 0), 16));  // 36x64
  c2 = register_module("c2", conv3(16, 32));                                     // 18x32
  c3 = register_module("c3", conv3(32, 64));                                     // 9x16
  c4 = register_module("c4", conv3(64, 64, 2));  // 9x16, dilated: wide context
  r4 = register_module("r4", conv1(64, 32));
  c5 = register_module("c5", conv3(32, 32));  // 18x32
  r5 = register_module("r5", conv1(32, 16));
  head = register_module("head", conv3(16, 3));  // 36x64
  auto u = torch::linspace(-1.0, 1.0, kNetWidth)
               .view({1, 1, 1, kNetWidth})
               .expand({1, 1, kNetHeight, kNetWidth});
  auto v = torch::linspace(-1.0, 1.0, kNetHeight)
               .view({1, 1, kNetHeight, 1})
               .expand({1, 1, kNetHeight, kNetWidth});
  coords = register_buffer("coords", torch::cat({u, v}, 1).contiguous());
}

torch::Tensor HeatmapNet::forward(const torch::Tensor& x) {
  const auto n = x.size(0);
  auto t = use_coords ? torch::cat({x, coords.expand({n, 2, kNetHeight, kNetWidth})}, 1) : x;
  const auto e1 = torch::relu(c1(t));              // 16 x 36x64
  const auto e2 = torch::relu(c2(max_pool2(e1)));  // 32 x 18x32
  auto e3 = torch::relu(c3(max_pool2(e2)));        // 64 x 9x16
  e3 = torch::relu(c4(e3)) + e3;
  auto up = F::interpolate(r4(e3), F::InterpolateFuncOptions()
                                       .size(std::vector<int64_t>{kNetHeight / 2, kNetWidth / 2})
                                       .mode(torch::kBilinear)
                                       .align_corners(false));
  const auto d2 = torch::relu(c5(up + e2));  // 32 x 18x32
  up = F::interpolate(r5(d2), F::InterpolateFuncOptions()
                                  .size(std::vector<int64_t>{kNetHeight, kNetWidth})
                                  .mode(torch::kBilinear)
                                  .align_corners(false));
  const auto out = head(torch::relu(up + e1));  // 3 x 36x64
  if (!torch::GradMode::is_enabled()) {
    // Inference: tanh in place on the angle channels of an NCHW copy. With a channels-last
    // input (to_inference_layout) the head's output is channels-last, whose channel slices are
    // strided: slicing, tanh and cat on them took 0.6 ms for a batch of four, this 0.07 ms.
    auto o = out.contiguous();
    o.slice(1, 1, 3).tanh_();
    return o;
  }
  return torch::cat({out.slice(1, 0, 1), torch::tanh(out.slice(1, 1, 3))}, 1);
}

std::shared_ptr<GraspNet> make_net(const LearnConfig& config) {
  if (config.architecture == Architecture::kPaper) return std::make_shared<PaperNet>();
  return std::make_shared<HeatmapNet>(config.coord_channels);
}

torch::Tensor make_batch_input(const std::vector<NetFrame>& frames, const NormStats& stats) {
  const int64_t plane = int64_t(kInputChannels) * kNetHeight * kNetWidth;
  auto x = torch::empty({int64_t(frames.size()), kInputChannels, kNetHeight, kNetWidth});
  float* p = x.data_ptr<float>();
  for (std::size_t i = 0; i < frames.size(); ++i) write_input_chw(frames[i], stats, p + i * plane);
  return x;
}

namespace {
// Gaussian label maps (N, H, W), peak 1 at the label (which may lie slightly outside the frame).
torch::Tensor gaussian_maps(const std::vector<GraspLabel>& labels, double sigma) {
  const int64_t n = int64_t(labels.size());
  auto g = torch::empty({n, kNetHeight, kNetWidth});
  float* p = g.data_ptr<float>();
  const double k = -0.5 / (sigma * sigma);
  for (int64_t i = 0; i < n; ++i)
    for (int v = 0; v < kNetHeight; ++v)
      for (int u = 0; u < kNetWidth; ++u) {
        const double du = u - labels[i].u_px, dv = v - labels[i].v_px;
        p[(i * kNetHeight + v) * kNetWidth + u] = float(std::exp(k * (du * du + dv * dv)));
      }
  return g;
}
}  // namespace

torch::Tensor loss(Architecture a, const torch::Tensor& out, const std::vector<GraspLabel>& labels,
                   const LearnConfig& config) {
  const int64_t n = int64_t(labels.size());
  if (a == Architecture::kPaper) {
    auto target = torch::empty({n, 3});
    auto acc = target.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i) {
      acc[i][0] = float(labels[i].u_px / kNetWidth);
      acc[i][1] = float(labels[i].v_px / kNetHeight);
      acc[i][2] = float(labels[i].theta_deg / 180.0);
    }
    return torch::l1_loss(out, target);
  }
  const auto g = gaussian_maps(labels, config.heatmap_sigma_px);  // (N, H, W)
  const auto g_sum = g.flatten(1).sum(1, true).clamp_min(1e-6);
  const auto target_p = g.flatten(1) / g_sum;  // (N, HW), sums to 1
  const auto log_p = torch::log_softmax(out.select(1, 0).flatten(1), 1);
  const auto kl = (target_p * (torch::log(target_p.clamp_min(1e-12)) - log_p)).sum(1).mean();
  auto ang = torch::empty({n, 2, 1, 1});
  auto acc = ang.accessor<float, 4>();
  for (int64_t i = 0; i < n; ++i) {
    const double t = 2.0 * deg_to_rad(labels[i].theta_deg);
    acc[i][0][0][0] = float(std::cos(t));
    acc[i][1][0][0] = float(std::sin(t));
  }
  const auto w = g.unsqueeze(1);                                   // (N, 1, H, W)
  const auto sq = (out.slice(1, 1, 3) - ang).pow(2).sum(1, true);  // (N, 1, H, W)
  const auto angle = (w * sq).sum() / w.sum().clamp_min(1e-6);
  return kl + angle;
}

torch::Tensor to_inference_layout(const torch::Tensor& x) {
  return x.contiguous(at::MemoryFormat::ChannelsLast);
}

torch::Tensor forward_with_flips(GraspNet& net, const torch::Tensor& x_in) {
  // The batch of four per frame, g = 0..3: the frame, mirrored over u (W), over v (H), and both
  // (the half turn); each flip is its own inverse. Written straight into a channels-last batch
  // (N, H, W, C physically): 4N x H x W x C floats, one pass over the input.
  const auto x = x_in.contiguous();
  const int64_t n = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3), HW = H * W;
  auto batch =
      torch::empty({4 * n, C, H, W}, x.options().memory_format(at::MemoryFormat::ChannelsLast));
  const float* xi = x.data_ptr<float>();
  float* b = batch.data_ptr<float>();
  auto flip_u = [](int g) { return g == 1 || g == 3; };
  auto flip_v = [](int g) { return g == 2 || g == 3; };
  for (int g = 0; g < 4; ++g)
    for (int64_t i = 0; i < n; ++i) {
      float* dst = b + (g * n + i) * HW * C;
      const float* src = xi + i * C * HW;
      for (int64_t v = 0; v < H; ++v) {
        const int64_t sv = flip_v(g) ? H - 1 - v : v;
        for (int64_t u = 0; u < W; ++u) {
          const int64_t su = flip_u(g) ? W - 1 - u : u;
          for (int64_t c = 0; c < C; ++c) dst[(v * W + u) * C + c] = src[c * HW + sv * W + su];
        }
      }
    }
  const auto out = net.forward(batch).contiguous();  // (4N, 3, H, W)
  // Softmax over the pixels of every map, then each map read back in the frame's pixels and the
  // four averaged in one pass (a single mirror maps θ to 180° - θ: cos 2θ stays, sin 2θ changes
  // sign). Channel 0 holds the log of the mean probability, so decode's softmax recovers it.
  const auto prob = torch::softmax(out.select(1, 0).reshape({4 * n, HW}), 1).contiguous();
  auto avg = torch::empty({n, 3, H, W});
  const float* P = prob.data_ptr<float>();
  const float* O = out.data_ptr<float>();
  float* A = avg.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    float* ap = A + i * 3 * HW;
    std::fill(ap, ap + 3 * HW, 0.f);
    for (int g = 0; g < 4; ++g) {
      const float* pg = P + (g * n + i) * HW;
      const float* og = O + (g * n + i) * 3 * HW;
      const float sin_sign = flip_u(g) != flip_v(g) ? -1.f : 1.f;
      for (int64_t v = 0; v < H; ++v) {
        const int64_t sv = flip_v(g) ? H - 1 - v : v;
        for (int64_t u = 0; u < W; ++u) {
          const int64_t q = sv * W + (flip_u(g) ? W - 1 - u : u), p = v * W + u;
          ap[p] += pg[q];
          ap[HW + p] += og[HW + q];
          ap[2 * HW + p] += sin_sign * og[2 * HW + q];
        }
      }
    }
    for (int64_t p = 0; p < HW; ++p) {
      ap[p] = std::log(std::max(ap[p] / 4.f, 1e-30f));
      ap[HW + p] /= 4.f;
      ap[2 * HW + p] /= 4.f;
    }
  }
  return avg;
}

torch::Tensor forward_with_flips_reference(GraspNet& net, const torch::Tensor& x) {
  const int64_t n = x.size(0);
  const std::vector<std::vector<int64_t>> dims = {{}, {3}, {2}, {2, 3}};
  std::vector<torch::Tensor> mapped;
  for (const auto& d : dims) {
    auto o = net.forward(d.empty() ? x.contiguous() : x.flip(d).contiguous());
    if (!d.empty()) o = o.flip(d);
    if (d.size() == 1) o = torch::cat({o.slice(1, 0, 2), -o.slice(1, 2, 3)}, 1);
    mapped.push_back(o);
  }
  (void)n;
  return average_heatmap_outputs(mapped);
}

torch::Tensor average_heatmap_outputs(const std::vector<torch::Tensor>& outputs) {
  if (outputs.size() == 1) return outputs.front();
  const int64_t n = outputs.front().size(0);
  torch::Tensor prob_sum, angle_sum;
  for (std::size_t g = 0; g < outputs.size(); ++g) {
    const auto& o = outputs[g];
    const auto p = torch::softmax(o.select(1, 0).flatten(1), 1);  // (N, HW)
    const auto ang = o.slice(1, 1, 3);
    prob_sum = g == 0 ? p : prob_sum + p;
    angle_sum = g == 0 ? ang : angle_sum + ang;
  }
  const double k = double(outputs.size());
  const auto logit =
      torch::log((prob_sum / k).clamp_min(1e-30)).view({n, 1, kNetHeight, kNetWidth});
  return torch::cat({logit, angle_sum / k}, 1);
}

std::vector<std::vector<GraspProposal>> decode(Architecture a, const torch::Tensor& out_in,
                                               const LearnConfig& config,
                                               std::vector<bool>* hedged) {
  const auto out = out_in.contiguous();
  const int64_t n = out.size(0);
  std::vector<std::vector<GraspProposal>> result(n);
  if (hedged) hedged->assign(std::size_t(n), false);
  if (a == Architecture::kPaper) {
    auto acc = out.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i) {
      GraspProposal p;
      p.uv_px = {double(acc[i][0]) * kNetWidth, double(acc[i][1]) * kNetHeight};
      p.theta_image_rad = wrap_half_turn(deg_to_rad(double(acc[i][2]) * 180.0));
      p.score = 1.0;
      result[i].push_back(p);
    }
    return result;
  }
  const auto prob =
      torch::softmax(out.select(1, 0).flatten(1), 1).view({n, kNetHeight, kNetWidth}).contiguous();
  const auto cs = out.slice(1, 1, 3).contiguous();
  auto P = prob.accessor<float, 3>();
  auto A = cs.accessor<float, 4>();
  const double min_d2 = config.peak_min_distance_px * config.peak_min_distance_px;
  const double r2 = kHitRadiusPx * kHitRadiusPx;
  for (int64_t i = 0; i < n; ++i) {
    if (config.rank == PeakRanking::kCoverage) {
      result[i] = coverage_proposals(&P[i][0][0], &A[i][0][0][0], &A[i][1][0][0], config.top_k);
      const bool h = hedge_best(result[i], &P[i][0][0], &A[i][0][0][0], &A[i][1][0][0], config);
      if (hedged) (*hedged)[std::size_t(i)] = h;
      continue;
    }
    // Local maxima of the probability map (3x3 neighbourhood), strongest first.
    std::vector<std::pair<float, int>> peaks;
    for (int v = 0; v < kNetHeight; ++v)
      for (int u = 0; u < kNetWidth; ++u) {
        const float c = P[i][v][u];
        bool is_max = true;
        for (int dv = -1; dv <= 1 && is_max; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int uu = u + du, vv = v + dv;
            if ((du || dv) && uu >= 0 && vv >= 0 && uu < kNetWidth && vv < kNetHeight &&
                P[i][vv][uu] > c) {
              is_max = false;
              break;
            }
          }
        if (is_max) peaks.push_back({c, v * kNetWidth + u});
      }
    std::sort(peaks.begin(), peaks.end(), [](const auto& x, const auto& y) {
      return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    struct Candidate {
      GraspProposal p;
      double hit_mass = 0, expected_px = 0;
    };
    std::vector<Candidate> cands;
    for (const auto& [value, idx] : peaks) {
      if (int(cands.size()) >= kMaxCandidates) break;
      const int u = idx % kNetWidth, v = idx / kNetWidth;
      bool too_close = false;
      for (const auto& q : cands)
        if ((q.p.uv_px - Eigen::Vector2d(u, v)).squaredNorm() < min_d2) too_close = true;
      if (too_close) continue;
      // Sub-pixel position and angle: probability-weighted means over the 3x3 window.
      double mass = 0, su = 0, sv = 0, sc = 0, ss = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= kNetWidth || vv >= kNetHeight) continue;
          const double w = P[i][vv][uu];
          mass += w;
          su += w * uu;
          sv += w * vv;
          sc += w * A[i][0][vv][uu];
          ss += w * A[i][1][vv][uu];
        }
      Candidate c;
      c.p.uv_px = {su / mass, sv / mass};
      c.p.theta_image_rad = wrap_half_turn(0.5 * std::atan2(ss, sc));
      // The model's probability that the labelled grasp lies within the hit radius of this
      // point, and its expected distance to it.
      // (The hit mass is summed over the window that can hold the disc, in the same row-major
      // order as over the whole map; the expected distance only when it ranks.)
      const bool need_expected = config.rank == PeakRanking::kExpectedDistance;
      const int r = int(std::ceil(kHitRadiusPx)) + 1;
      const int v0 = need_expected ? 0 : std::max(0, int(std::floor(c.p.uv_px.y())) - r),
                v1 = need_expected ? kNetHeight - 1
                                   : std::min(kNetHeight - 1, int(std::ceil(c.p.uv_px.y())) + r),
                u0 = need_expected ? 0 : std::max(0, int(std::floor(c.p.uv_px.x())) - r),
                u1 = need_expected ? kNetWidth - 1
                                   : std::min(kNetWidth - 1, int(std::ceil(c.p.uv_px.x())) + r);
      for (int vv = v0; vv <= v1; ++vv)
        for (int uu = u0; uu <= u1; ++uu) {
          const double d2 = (Eigen::Vector2d(uu, vv) - c.p.uv_px).squaredNorm();
          const double w = P[i][vv][uu];
          if (d2 < r2) c.hit_mass += w;
          if (need_expected) c.expected_px += w * std::sqrt(d2);
        }
      c.p.score = c.hit_mass;
      cands.push_back(c);
    }
    if (config.rank == PeakRanking::kExpectedDistance)
      std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
        return a.expected_px < b.expected_px;
      });
    else if (config.rank == PeakRanking::kHitMass || config.rank == PeakRanking::kMedian)
      std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
        return a.hit_mass > b.hit_mass;
      });
    if (config.rank == PeakRanking::kMedian) {
      // The geometric median of the map: the prediction of least expected distance to the grasp
      // when the map is the model's belief.
      Candidate m;
      m.p = median_proposal(&P[i][0][0], &A[i][0][0][0], &A[i][1][0][0], 1.0);
      m.hit_mass = m.p.score.value_or(0.0);
      cands.insert(cands.begin(), m);
    }
    for (int k = 0; k < std::min<int>(config.top_k, int(cands.size())); ++k)
      result[i].push_back(cands[k].p);
    const bool h = hedge_best(result[i], &P[i][0][0], &A[i][0][0][0], &A[i][1][0][0], config);
    if (hedged) (*hedged)[std::size_t(i)] = h;
  }
  return result;
}

}  // namespace clearbag::learn::detail

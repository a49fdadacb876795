#include "clearbag/learn/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::learn {

double position_error_px(const Eigen::Vector2d& uv_px, const GraspLabel& label) {
  return std::hypot(uv_px.x() - label.u_px, uv_px.y() - label.v_px);
}

double angle_error_deg(double theta_image_rad, const GraspLabel& label) {
  return rad_to_deg(undirected_angle_distance(theta_image_rad, deg_to_rad(label.theta_deg)));
}

bool is_hit(const GraspProposal& p, const GraspLabel& label) {
  return position_error_px(p.uv_px, label) < kHitPositionPx &&
         angle_error_deg(p.theta_image_rad, label) < kHitAngleDeg;
}

Eigen::Vector2d geometric_median_px(const float* p, int width, int height) {
  if (!p || width < 1 || height < 1) throw InputError("geometric_median_px: empty map");
  double total = 0, mu = 0, mv = 0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double w = p[v * width + u];
      if (!(w >= 0) || !std::isfinite(w))
        throw InputError("geometric_median_px: negative or non-finite weight");
      total += w;
      mu += w * u;
      mv += w * v;
    }
  if (!(total > 0)) throw InputError("geometric_median_px: all weights are zero");
  mu /= total;
  mv /= total;
  for (int it = 0; it < 100; ++it) {
    double wsum = 0, su = 0, sv = 0;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        // A floor on the distance keeps the step finite when the estimate sits on a pixel.
        // (sqrt of the sum of squares rather than std::hypot: the same distance at 64x36,
        // several times faster; this loop dominates the hedged decoding's cost.)
        const double du = u - mu, dv = v - mv;
        const double w = p[v * width + u] / std::max(1e-6, std::sqrt(du * du + dv * dv));
        wsum += w;
        su += w * u;
        sv += w * v;
      }
    const double nu = su / wsum, nv = sv / wsum;
    const double step = std::hypot(nu - mu, nv - mv);
    mu = nu;
    mv = nv;
    if (step < 1e-4) break;
  }
  return {mu, mv};
}

std::vector<CoveragePick> greedy_coverage_px(const float* prob, int width, int height, int k,
                                             double radius_px) {
  if (!prob || width < 1 || height < 1) throw InputError("greedy_coverage_px: empty map");
  if (!(radius_px > 0 && radius_px < 64))
    throw InputError("greedy_coverage_px: radius must be in (0, 64) px");
  const int W = width, H = height;
  std::vector<double> rest(prob, prob + std::size_t(W) * H);  // probability not yet covered
  for (double w : rest)
    if (!(w >= 0) || !std::isfinite(w))
      throw InputError("greedy_coverage_px: negative or non-finite weight");
  // The disc (pixel centres closer than the radius) as row half-widths: row dv spans
  // u - half[dv] .. u + half[dv].
  const int r = int(std::ceil(radius_px));
  std::vector<int> half(2 * r + 1, -1);
  for (int dv = -r; dv <= r; ++dv)
    for (int du = 0; du <= r; ++du)
      if (du * du + dv * dv < radius_px * radius_px) half[dv + r] = du;
  // Row prefix sums of the uncovered mass: row v's sum over [a, b] is pre[v][b + 1] - pre[v][a].
  std::vector<double> pre(std::size_t(W + 1) * H, 0.0);
  auto update_row = [&](int v) {
    double* p = &pre[std::size_t(v) * (W + 1)];
    p[0] = 0;
    for (int u = 0; u < W; ++u) p[u + 1] = p[u] + rest[std::size_t(v) * W + u];
  };
  for (int v = 0; v < H; ++v) update_row(v);
  auto disc_mass = [&](int u, int v) {
    double m = 0;
    for (int dv = -r; dv <= r; ++dv) {
      const int vv = v + dv, h = half[dv + r];
      if (h < 0 || vv < 0 || vv >= H) continue;
      const int a = std::max(0, u - h), b = std::min(W - 1, u + h);
      const double* p = &pre[std::size_t(vv) * (W + 1)];
      m += p[b + 1] - p[a];
    }
    return std::max(0.0, m);  // (prefix differences of an all-zero row can be -0 or tiny)
  };
  std::vector<double> mass(rest.size());  // uncovered mass within each pixel's disc
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) mass[std::size_t(v) * W + u] = disc_mass(u, v);
  std::vector<CoveragePick> out;
  for (int j = 0; j < k; ++j) {
    const auto best = std::size_t(std::max_element(mass.begin(), mass.end()) - mass.begin());
    if (!(mass[best] > 1e-12)) break;
    const int u = int(best % W), v = int(best / W);
    out.push_back({Eigen::Vector2d(u, v), mass[best]});
    for (int dv = -r; dv <= r; ++dv) {
      const int vv = v + dv, h = half[dv + r];
      if (h < 0 || vv < 0 || vv >= H) continue;
      for (int uu = std::max(0, u - h); uu <= std::min(W - 1, u + h); ++uu)
        rest[std::size_t(vv) * W + uu] = 0;
      update_row(vv);
    }
    // Only discs that overlapped the covered one (centres within twice the radius) change.
    for (int vv = std::max(0, v - 2 * r); vv <= std::min(H - 1, v + 2 * r); ++vv)
      for (int uu = std::max(0, u - 2 * r); uu <= std::min(W - 1, u + 2 * r); ++uu)
        mass[std::size_t(vv) * W + uu] = disc_mass(uu, vv);
  }
  return out;
}

Metrics compute_metrics(const std::vector<std::vector<GraspProposal>>& predictions,
                        const std::vector<GraspLabel>& labels, bool multi_modal) {
  if (predictions.size() != labels.size())
    throw InputError("compute_metrics: " + std::to_string(predictions.size()) +
                     " predictions for " + std::to_string(labels.size()) + " labels");
  Metrics m;
  m.frames = int(labels.size());
  std::vector<double> pos;
  double angle_sum = 0;
  int hits = 0, hits3 = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto& p = predictions[i];
    if (p.empty()) {
      ++m.no_grasp;
      continue;
    }
    pos.push_back(position_error_px(p[0].uv_px, labels[i]));
    angle_sum += angle_error_deg(p[0].theta_image_rad, labels[i]);
    if (is_hit(p[0], labels[i])) ++hits;
    for (std::size_t j = 0; j < std::min<std::size_t>(3, p.size()); ++j)
      if (is_hit(p[j], labels[i])) {
        ++hits3;
        break;
      }
  }
  if (!pos.empty()) {
    double s = 0;
    for (double e : pos) s += e;
    m.mean_px = s / pos.size();
    m.mean_angle_deg = angle_sum / pos.size();
    std::vector<double> sorted = pos;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    m.median_px = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  } else {
    m.mean_px = m.median_px = m.mean_angle_deg = std::nan("");
  }
  if (m.frames > 0) {
    m.hit_rate = double(hits) / m.frames;
    if (multi_modal) m.top3_hit_rate = double(hits3) / m.frames;
  }
  return m;
}

}  // namespace clearbag::learn

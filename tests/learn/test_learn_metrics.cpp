// Metric functions on hand-made cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/learn/metrics.hpp"
#include "clearbag/learn/trainer.hpp"

using namespace clearbag;
using namespace clearbag::learn;

namespace {
GraspProposal prop(double u, double v, double deg) {
  GraspProposal p;
  p.uv_px = {u, v};
  p.theta_image_rad = wrap_half_turn(deg_to_rad(deg));
  return p;
}
}  // namespace

TEST(LearnMetrics, AngleErrorIsUndirected) {
  EXPECT_NEAR(angle_error_deg(deg_to_rad(179), {0, 0, 1}), 2.0, 1e-9);
  EXPECT_NEAR(angle_error_deg(deg_to_rad(1), {0, 0, 179}), 2.0, 1e-9);
  EXPECT_NEAR(angle_error_deg(deg_to_rad(90), {0, 0, 0}), 90.0, 1e-9);
  EXPECT_NEAR(angle_error_deg(deg_to_rad(200), {0, 0, 10}), 10.0, 1e-9);
}

TEST(LearnMetrics, PositionErrorAndHitThresholds) {
  EXPECT_DOUBLE_EQ(position_error_px({3, 4}, {0, 0, 0}), 5.0);
  EXPECT_TRUE(is_hit(prop(3.9, 0, 19.9), {0, 0, 0}));
  EXPECT_FALSE(is_hit(prop(4.0, 0, 0), {0, 0, 0}));  // 4 px is not < 4 px
  EXPECT_FALSE(is_hit(prop(0, 0, 20.5), {0, 0, 0}));
  EXPECT_TRUE(is_hit(prop(1, 1, 170), {0, 0, 5}));  // 15° across the wrap
}

TEST(LearnMetrics, ComputeMetricsOnAHandMadeSet) {
  const std::vector<GraspLabel> labels{{10, 10, 0}, {20, 20, 90}, {30, 5, 45}, {0, 0, 0}};
  const std::vector<std::vector<GraspProposal>> pred{
      {prop(13, 14, 0), prop(10, 11, 10)},  // best 5 px off (miss), second a hit
      {prop(20, 21, 100)},                  // 1 px, 10°: hit
      {prop(30, 5, 135)},                   // 0 px, 90°: miss
      {}};                                  // no grasp
  const Metrics m = compute_metrics(pred, labels, true);
  EXPECT_EQ(m.frames, 4);
  EXPECT_EQ(m.no_grasp, 1);
  EXPECT_DOUBLE_EQ(m.mean_px, 2.0);
  EXPECT_DOUBLE_EQ(m.median_px, 1.0);
  EXPECT_NEAR(m.mean_angle_deg, 100.0 / 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.hit_rate, 0.25);
  ASSERT_TRUE(m.top3_hit_rate.has_value());
  EXPECT_DOUBLE_EQ(*m.top3_hit_rate, 0.5);
  EXPECT_FALSE(compute_metrics(pred, labels, false).top3_hit_rate.has_value());
  EXPECT_THROW(compute_metrics(pred, {labels[0]}, true), InputError);
}

TEST(LearnMetrics, MeanLabelAveragesUndirectedAngles) {
  const GraspLabel m = mean_label({{0, 0, 179}, {10, 20, 1}});
  EXPECT_DOUBLE_EQ(m.u_px, 5);
  EXPECT_DOUBLE_EQ(m.v_px, 10);
  EXPECT_NEAR(undirected_angle_distance(deg_to_rad(m.theta_deg), 0.0), 0.0, 1e-9);  // not 90°
}

namespace {
// Expected distance [px] from `uv` to a pixel drawn from the map, by direct summation.
double expected_distance(const std::vector<float>& p, int w, int h, const Eigen::Vector2d& uv) {
  double s = 0, total = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      s += p[v * w + u] * std::hypot(u - uv.x(), v - uv.y());
      total += p[v * w + u];
    }
  return s / total;
}
}  // namespace

TEST(LearnMetrics, GeometricMedianSitsOnAMajorityMassNotAtTheMean) {
  // 60 % of the mass on one pixel: the median is that pixel (a weight of at least half wins),
  // while the mean lies between the two blobs.
  const int w = 64, h = 36;
  std::vector<float> p(w * h, 0.f);
  p[5 * w + 10] = 0.6f;
  p[30 * w + 50] = 0.2f;
  p[30 * w + 51] = 0.2f;
  const Eigen::Vector2d m = geometric_median_px(p.data(), w, h);
  EXPECT_NEAR(m.x(), 10.0, 0.05);
  EXPECT_NEAR(m.y(), 5.0, 0.05);
}

TEST(LearnMetrics, GeometricMedianBeatsEveryPixelOnExpectedDistance) {
  // Three blobs: no pixel has a lower expected distance than the median (brute force check).
  const int w = 64, h = 36;
  std::vector<float> p(w * h, 0.f);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      p[v * w + u] = float(std::exp(-0.1 * (std::pow(u - 8, 2) + std::pow(v - 6, 2))) +
                           std::exp(-0.1 * (std::pow(u - 55, 2) + std::pow(v - 10, 2))) +
                           0.7 * std::exp(-0.1 * (std::pow(u - 30, 2) + std::pow(v - 32, 2))));
  const Eigen::Vector2d m = geometric_median_px(p.data(), w, h);
  const double best = expected_distance(p, w, h, m);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      ASSERT_LE(best, expected_distance(p, w, h, Eigen::Vector2d(u, v)) + 1e-6) << u << "," << v;
  // The weighted mean (Weiszfeld's starting point) is worse here (22.82 against 22.75 px).
  double su = 0, sv = 0, total = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      su += p[v * w + u] * u;
      sv += p[v * w + u] * v;
      total += p[v * w + u];
    }
  EXPECT_LT(best + 0.05, expected_distance(p, w, h, {su / total, sv / total}));
  std::vector<float> zero(w * h, 0.f);
  EXPECT_THROW(geometric_median_px(zero.data(), w, h), InputError);
}

TEST(GreedyCoverage, OnePickCoversTwoNearbyModesThatPeaksWouldSplit) {
  // Two modes 5 px apart (each its own peak for a 3 px suppression radius, and neither within the
  // other's 4 px hit disc) and a stronger far one: one point between the two covers both.
  const int w = 64, h = 36;
  std::vector<float> p(w * h, 0.f);
  p[10 * w + 10] = 0.3f;
  p[10 * w + 15] = 0.3f;
  p[25 * w + 50] = 0.4f;
  const auto picks = greedy_coverage_px(p.data(), w, h, 3);
  ASSERT_EQ(picks.size(), 2u);  // nothing is left to cover after two
  EXPECT_NEAR(picks[0].mass, 0.6, 1e-6);
  EXPECT_LT((picks[0].uv_px - Eigen::Vector2d(10, 10)).norm(), kHitPositionPx);
  EXPECT_LT((picks[0].uv_px - Eigen::Vector2d(15, 10)).norm(), kHitPositionPx);
  EXPECT_NEAR(picks[1].mass, 0.4, 1e-6);
  EXPECT_LT((picks[1].uv_px - Eigen::Vector2d(50, 25)).norm(), kHitPositionPx);
}

TEST(GreedyCoverage, EachPickTakesTheMostUncoveredMassByBruteForce) {
  const int w = 64, h = 36;
  std::vector<float> p(w * h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(0, 1);
  for (auto& x : p) x = std::pow(U(rng), 8.f);  // a few strong pixels among many weak ones
  const auto picks = greedy_coverage_px(p.data(), w, h, 5);
  ASSERT_EQ(picks.size(), 5u);
  std::vector<bool> covered(w * h, false);
  for (const auto& pick : picks) {
    auto uncovered_mass = [&](int u0, int v0) {
      double m = 0;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (!covered[v * w + u] && std::hypot(u - u0, v - v0) < kHitPositionPx) m += p[v * w + u];
      return m;
    };
    double best = 0;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) best = std::max(best, uncovered_mass(u, v));
    EXPECT_NEAR(pick.mass, best, 1e-9);
    EXPECT_NEAR(pick.mass, uncovered_mass(int(pick.uv_px.x()), int(pick.uv_px.y())), 1e-9);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        if ((Eigen::Vector2d(u, v) - pick.uv_px).norm() < kHitPositionPx) covered[v * w + u] = true;
  }
  EXPECT_GE(picks[0].mass, picks[1].mass);
  std::vector<float> bad(w * h, 0.f);
  bad[3] = -1.f;
  EXPECT_THROW(greedy_coverage_px(bad.data(), w, h, 3), InputError);
  EXPECT_THROW(greedy_coverage_px(p.data(), w, h, 3, 0.0), InputError);
}

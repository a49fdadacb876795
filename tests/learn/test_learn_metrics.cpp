// Metric functions on hand-made cases.
#include <gtest/gtest.h>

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

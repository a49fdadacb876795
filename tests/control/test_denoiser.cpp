#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::control;

namespace {
GraspPose pose(double x, double y, double theta_deg) {
  GraspPose g;
  g.p_WG << x, y, -0.015;
  g.theta_rad = deg_to_rad(theta_deg);
  return g;
}
DenoiserConfig no_early() {
  DenoiserConfig c;
  c.early_decision = false;
  return c;
}
}  // namespace

TEST(Denoiser, PicksTheBiggestClusterAndReturnsItsCentroid) {
  Denoiser d(no_early());
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.002);
  // 30 around A, 20 around B, 10 scattered; interleaved in time
  const Eigen::Vector2d A(0.55, 0.08), B(0.60, 0.02);
  double t = 0.0;
  for (int k = 0; k < 30; ++k) {
    d.add(pose(A.x() + n(rng), A.y() + n(rng), 40.0), t += 0.05);
    if (k < 20) d.add(pose(B.x() + n(rng), B.y() + n(rng), 100.0), t += 0.05);
    if (k < 10) d.add(pose(0.4 + 0.03 * k, -0.1, 10.0 * k), t += 0.05);
  }
  const auto best = d.best();
  ASSERT_TRUE(best);
  EXPECT_NEAR(best->pose.p_WG.x(), A.x(), 0.0015);
  EXPECT_NEAR(best->pose.p_WG.y(), A.y(), 0.0015);
  EXPECT_NEAR(best->pose.theta_rad, deg_to_rad(40.0), 1e-9);
  EXPECT_GE(best->size, 25);
  EXPECT_LT(best->position_spread_m, 0.005);
  // the exposed clusters: A first, then B
  const auto cl = d.clusters();
  ASSERT_GE(cl.size(), 2u);
  EXPECT_NEAR((cl[0].pose.p_WG.head<2>() - A).norm(), 0.0, 0.002);
  EXPECT_NEAR((cl[1].pose.p_WG.head<2>() - B).norm(), 0.0, 0.002);
  int total = 0;
  for (const auto& c : cl) total += c.size;
  EXPECT_EQ(total, d.size());  // a partition
}

TEST(Denoiser, CentroidIsTheMeanOfTheClusterNotTheWinningProposal) {
  Denoiser d(no_early());
  // a tight pair of lines: winner in the middle has the most neighbours, centroid is the mean
  d.add(pose(0.500, 0.0, 0), 0.0);
  d.add(pose(0.504, 0.0, 0), 0.1);
  d.add(pose(0.506, 0.0, 0), 0.2);
  d.add(pose(0.508, 0.0, 0), 0.3);
  const auto b = d.best();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->size, 4);
  EXPECT_NEAR(b->pose.p_WG.x(), (0.500 + 0.504 + 0.506 + 0.508) / 4.0, 1e-12);
}

TEST(Denoiser, ThetaIsPeriodicModuloPi) {
  // 170 and 10 degrees are 20 degrees apart: a cluster at 175..185 (i.e. 175..179, 0..5) must come
  // out near 0/180, never near 90 (which a plain mean would give)
  Denoiser d(no_early());
  double t = 0.0;
  for (double th : {172.0, 175.0, 178.0, 179.0, 1.0, 3.0, 6.0, 8.0, 90.0})
    d.add(pose(0.5, 0.1, th), t += 0.1);
  const auto b = d.best();
  ASSERT_TRUE(b);
  EXPECT_LT(undirected_angle_distance(b->pose.theta_rad, 0.0), deg_to_rad(6.0))
      << rad_to_deg(b->pose.theta_rad);
  EXPECT_GE(b->pose.theta_rad, 0.0);
  EXPECT_LT(b->pose.theta_rad, kPi);
  EXPECT_NEAR(rad_to_deg(undirected_angle_distance(deg_to_rad(170), deg_to_rad(10))), 20.0, 1e-9);
}

TEST(Denoiser, ThetaIsTheModeNotTheMean) {
  Denoiser d(no_early());
  double t = 0.0;
  for (int k = 0; k < 6; ++k) d.add(pose(0.5, 0.1, 30.0), t += 0.1);
  for (int k = 0; k < 4; ++k) d.add(pose(0.5, 0.1, 120.0), t += 0.1);
  EXPECT_NEAR(d.best()->pose.theta_rad, deg_to_rad(30.0), 1e-9);
}

TEST(Denoiser, WindowDropsOldProposalsAndHoldsAtMostMaxCount) {
  DenoiserConfig c = no_early();
  c.window_s = 2.0;
  c.max_count = 50;
  Denoiser d(c);
  // old cluster at A, then a new one at B: after the window has slid only B is left
  for (int k = 0; k < 30; ++k) d.add(pose(0.5, 0.0, 0), 0.01 * k);
  for (int k = 0; k < 10; ++k) d.add(pose(0.6, 0.1, 45), 3.0 + 0.01 * k);
  EXPECT_EQ(d.size(), 10);
  EXPECT_NEAR(d.best()->pose.p_WG.x(), 0.6, 1e-12);
  for (int k = 0; k < 100; ++k) d.add(pose(0.6, 0.1, 45), 3.5 + 0.001 * k);
  EXPECT_EQ(d.size(), 50);
  EXPECT_EQ(d.best()->size, 50);  // neighbour counts stay consistent through evictions
}

TEST(Denoiser, DecidesEarlyWhenOneClusterDominates) {
  DenoiserConfig c;
  c.early_share = 0.6;
  c.early_min_count = 20;
  Denoiser d(c);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.001);
  std::optional<double> decided_at;
  for (int k = 0; k < 200 && !decided_at; ++k) {
    const double t = 0.05 * k;                                             // 20 Hz
    const auto u = (k % 4 == 3) ? d.add(pose(0.3 + 0.01 * k, -0.2, 0), t)  // noise, 25 %
                                : d.add(pose(0.55 + n(rng), 0.08 + n(rng), 60), t);
    if (u.decided_now) decided_at = t;
  }
  ASSERT_TRUE(decided_at);
  ASSERT_TRUE(d.decision());
  EXPECT_TRUE(d.decision()->early);
  EXPECT_LT(*decided_at, 10.0);  // well before the 10 s window
  EXPECT_NEAR(d.decision()->decision_time_s, *decided_at, 1e-12);
  EXPECT_GE(d.decision()->cluster.size, 20);
  EXPECT_NEAR(d.decision()->cluster.pose.p_WG.x(), 0.55, 0.001);
}

TEST(Denoiser, WithoutADominantClusterDecidesWhenTheWindowIsFull) {
  Denoiser d;  // early decision on, but nothing dominates
  double t = 0.0;
  DenoiseUpdate u;
  int k = 0;
  while (!u.decided && t < 20.0) {
    u = d.add(pose(0.4 + 0.02 * (k % 10), 0.0, 0), t);  // 10 separate spots
    t += 0.05;
    ++k;
  }
  ASSERT_TRUE(d.decision());
  EXPECT_FALSE(d.decision()->early);
  EXPECT_NEAR(d.decision()->decision_time_s, 10.0, 0.051);
}

TEST(Denoiser, RejectsNaNOutOfOrderAndUnmappedProposals) {
  Denoiser d;
  EXPECT_EQ(d.add(pose(0.5, 0, 0), 1.0).rejected, DenoiseReject::kNone);
  EXPECT_EQ(d.add(pose(std::numeric_limits<double>::quiet_NaN(), 0, 0), 1.1).rejected,
            DenoiseReject::kNonFinite);
  EXPECT_EQ(d.add(pose(0.5, 0, 0), 0.5).rejected, DenoiseReject::kOutOfOrder);
  GraspProposal p;
  p.stamp_s = 2.0;
  EXPECT_EQ(d.add(p).rejected, DenoiseReject::kNoPose);
  EXPECT_EQ(d.size(), 1);
  EXPECT_EQ(d.rejected_count(), 3);
}

TEST(DenoiserConfig, ValidateNamesTheBadField) {
  DenoiserConfig c;
  c.neighbour_radius_m = 0.0;
  {
    const std::string msg = clearbag::test::config_error([&] { Denoiser d(c); });
    EXPECT_NE(msg.find("neighbour_radius_m"), std::string::npos)
        << "no ConfigError naming it: " << msg;
  }
}

TEST(Denoiser, IncrementalCountsMatchABruteForceRecount) {
  // second method: recount the winner's neighbours from scratch over the window
  DenoiserConfig c = no_early();
  c.window_s = 1.0;
  c.max_count = 80;
  Denoiser d(c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.03);
  for (int k = 0; k < 400; ++k) {
    d.add(pose(0.5 + u(rng), 0.1 + u(rng), 0), 0.004 * k);
    const auto w = d.window();
    int best_n = 0;
    for (size_t i = 0; i < w.size(); ++i) {
      int n = 0;
      for (size_t j = 0; j < w.size(); ++j)
        if ((w[i].first.p_WG - w[j].first.p_WG).norm() <= 0.01) ++n;
      best_n = std::max(best_n, n);
    }
    ASSERT_EQ(d.best()->size, best_n) << "after " << k;
  }
}

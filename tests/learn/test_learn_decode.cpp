// Decoding of the heatmap net: test-time flips, the edge-tangent angle, decode variants in
// cross-validation.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/learn/augment.hpp"
#include "clearbag/learn/edge_angle.hpp"
#include "clearbag/learn/evaluate.hpp"
#include "clearbag/learn/model.hpp"
#include "synthetic.hpp"

using namespace clearbag;
using namespace clearbag::learn;

namespace {
// An untrained heatmap net without coordinate channels (so that only the weights break symmetry).
GraspModel random_heatmap(bool flips) {
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  info.config.coord_channels = false;
  info.config.test_time_flips = flips;
  info.config.seed = 3;
  return GraspModel(info);
}
// Largest position [px] / angle [deg] difference between the best proposals of `a` and the
// images under `map_uv` / `map_theta` of those of `b`.
struct Diff {
  double px = 0, deg = 0;
};
template <class MapUv, class MapTheta>
Diff best_proposal_difference(const std::vector<GraspProposal>& a,
                              const std::vector<GraspProposal>& b, MapUv map_uv,
                              MapTheta map_theta) {
  Diff d;
  d.px = (a.front().uv_px - map_uv(b.front().uv_px)).norm();
  d.deg = rad_to_deg(
      undirected_angle_distance(a.front().theta_image_rad, map_theta(b.front().theta_image_rad)));
  return d;
}
}  // namespace

TEST(TestTimeFlips, MakeTheNetEquivariantToMirrorsAndTheHalfTurn) {
  const auto set = synth::synthetic_set(4, 31);
  const auto mirror_u = [](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(kNetWidth - 1 - p.x(), p.y());
  };
  const auto mirror_v = [](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(p.x(), kNetHeight - 1 - p.y());
  };
  const auto turn = [](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(kNetWidth - 1 - p.x(), kNetHeight - 1 - p.y());
  };
  const auto mirror_theta = [](double t) { return wrap_half_turn(kPi - t); };
  const auto same_theta = [](double t) { return t; };
  double plain_worst_px = 0;
  for (bool flips : {true, false}) {
    GraspModel model = random_heatmap(flips);
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
      const LabelledFrame f{set.frames[i], set.labels[i]};
      const auto p = model.predict(f.frame);
      const auto ph = model.predict(flip_horizontal(f).frame);
      const auto pv = model.predict(flip_vertical(f).frame);
      const auto pt = model.predict(rotate_180(f).frame);
      ASSERT_FALSE(p.empty());
      const Diff dh = best_proposal_difference(ph, p, mirror_u, mirror_theta);
      const Diff dv = best_proposal_difference(pv, p, mirror_v, mirror_theta);
      const Diff dt = best_proposal_difference(pt, p, turn, same_theta);
      if (flips) {
        // The flipped frame's peak, mapped back, is the frame's own peak.
        EXPECT_LT(dh.px, 1e-3) << "frame " << i;
        EXPECT_LT(dv.px, 1e-3) << "frame " << i;
        EXPECT_LT(dt.px, 1e-3) << "frame " << i;
        EXPECT_LT(dh.deg, 0.01) << "frame " << i;
        EXPECT_LT(dv.deg, 0.01) << "frame " << i;
        EXPECT_LT(dt.deg, 0.01) << "frame " << i;
      } else {
        plain_worst_px = std::max({plain_worst_px, dh.px, dv.px, dt.px});
      }
    }
  }
  // Without the flips the same net is not equivariant (so the check above can fail).
  EXPECT_GT(plain_worst_px, 0.5);
}

TEST(DefaultDecoding, IsTestTimeFlipsWithTheCoverageRankingAndTheEdgeAngle) {
  const auto set = synth::synthetic_set(3, 33);
  ModelInfo info;
  info.architecture = Architecture::kHeatmap;
  GraspModel by_default(info);  // LearnConfig{} decoding
  ModelInfo explicit_info = info;
  explicit_info.config.test_time_flips = true;
  explicit_info.config.rank = PeakRanking::kCoverage;
  explicit_info.config.angle_source = AngleSource::kEdge;
  GraspModel spelled_out(explicit_info);  // same seed: same weights
  ModelInfo old_info = info;
  old_info.config.test_time_flips = false;
  old_info.config.rank = PeakRanking::kHitMass;
  GraspModel session4(old_info);
  double differs_from_session4 = 0;
  for (const auto& frame : set.frames) {
    const auto a = by_default.predict(frame), b = spelled_out.predict(frame),
               c = session4.predict(frame);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    double total = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].uv_px, b[k].uv_px);
      EXPECT_EQ(a[k].theta_image_rad, b[k].theta_image_rad);
      EXPECT_EQ(a[k].score, b[k].score);
      ASSERT_TRUE(a[k].score.has_value());
      total += *a[k].score;
    }
    EXPECT_LE(total, 1.0 + 1e-9);  // coverage scores are disjoint masses
    ASSERT_FALSE(c.empty());
    differs_from_session4 = std::max(differs_from_session4, (a[0].uv_px - c[0].uv_px).norm());
  }
  // The decoding without flips and with hit mass gives other proposals, so the check can fail.
  EXPECT_GT(differs_from_session4, 1e-3);
}

TEST(EdgeAngle, IsTheTangentOfADrawnFilmEdge) {
  for (double theta_deg : {0.0, 30.0, 75.0, 90.0, 120.0, 161.0}) {
    // Green mat; "film" (grey) on one side of the line through c with direction (cos, -sin).
    cv::Mat img(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
    const double t = deg_to_rad(theta_deg);
    const Eigen::Vector2d c(31.3, 17.6), dir(std::cos(t), -std::sin(t)), nrm(-dir.y(), dir.x());
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u)
        if ((Eigen::Vector2d(u, v) - c).dot(nrm) > 0) img.at<cv::Vec3b>(v, u) = {200, 200, 200};
    const auto field = edge_field(img);
    const auto got = edge_tangent_rad(field, c);
    ASSERT_TRUE(got.has_value()) << theta_deg;
    // A few degrees of staircase on a hard, unsmoothed edge.
    EXPECT_LT(rad_to_deg(undirected_angle_distance(*got, t)), 6.0) << theta_deg;
  }
}

TEST(EdgeAngle, NoEdgeOnAFlatFrameOrAtANonFinitePointAndBadFramesThrow) {
  const cv::Mat flat(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
  const auto field = edge_field(flat);
  EXPECT_FALSE(edge_tangent_rad(field, {20, 10}).has_value());
  cv::Mat img = flat.clone();
  cv::rectangle(img, cv::Rect(0, 0, 32, 36), cv::Scalar(200, 200, 200), -1);
  const auto f2 = edge_field(img);
  EXPECT_TRUE(edge_tangent_rad(f2, {31.5, 10}).has_value());
  EXPECT_FALSE(edge_tangent_rad(f2, {NAN, 10}).has_value());
  // Far outside the frame: clamped to the top-right corner, which is flat mat.
  EXPECT_FALSE(edge_tangent_rad(f2, {500, -40}).has_value());
  EXPECT_TRUE(edge_tangent_rad(f2, {-500, 10}).has_value() == false);  // left column: flat film
  EXPECT_THROW(edge_field(cv::Mat()), InputError);
  EXPECT_THROW(edge_field(cv::Mat(36, 64, CV_32FC1, cv::Scalar(0.f))), InputError);
}

TEST(EdgeAngle, SnapMovesAPointOntoTheEdgeWithinTheRadiusOnly) {
  cv::Mat img(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
  cv::rectangle(img, cv::Rect(0, 0, 32, 36), cv::Scalar(200, 200, 200), -1);  // film: u <= 31
  const auto field = edge_field(img);
  // The edge lies between u = 31 and 32; the strongest tensor trace is on one of them.
  const Eigen::Vector2d s = snap_to_edge(field, {28.2, 10}, 4.0);
  EXPECT_TRUE(s.x() == 31 || s.x() == 32) << s.transpose();
  EXPECT_EQ(s.y(), 10);  // along the straight edge all are equal: the nearest
  // Out of reach, on a flat frame, or with radius 0: unchanged.
  EXPECT_EQ(snap_to_edge(field, {20.3, 10}, 3.0), Eigen::Vector2d(20.3, 10));
  const cv::Mat flat(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
  EXPECT_EQ(snap_to_edge(edge_field(flat), {28.2, 10}, 4.0), Eigen::Vector2d(28.2, 10));
  EXPECT_EQ(snap_to_edge(field, {28.2, 10}, 0.0), Eigen::Vector2d(28.2, 10));
}

TEST(EdgeAngle, PredictTakesTheEdgeTangentWhenAsked) {
  // A film edge at 40 degrees through the whole frame: every proposal of an (untrained) heatmap
  // net decoded with edge angles lies on or near it and takes its tangent where there is an edge.
  NetFrame f;
  f.color_bgr = cv::Mat(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
  f.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
  const double t = deg_to_rad(40.0);
  const Eigen::Vector2d c(32, 18), dir(std::cos(t), -std::sin(t)), nrm(-dir.y(), dir.x());
  for (int v = 0; v < kNetHeight; ++v)
    for (int u = 0; u < kNetWidth; ++u)
      if ((Eigen::Vector2d(u, v) - c).dot(nrm) > 0)
        f.color_bgr.at<cv::Vec3b>(v, u) = {200, 200, 200};
  GraspModel model = random_heatmap(false);
  model.mutable_info().config.angle_source = AngleSource::kEdge;
  const auto props = model.predict(f);
  ASSERT_FALSE(props.empty());
  const auto field = edge_field(f.color_bgr);
  int on_edge = 0;
  for (const auto& p : props) {
    const auto e = edge_tangent_rad(field, p.uv_px);
    if (!e) continue;
    ++on_edge;
    EXPECT_NEAR(p.theta_image_rad, *e, 1e-12);
  }
  // Proposals next to the edge (within 2 px) have its angle.
  for (const auto& p : props)
    if (std::abs((p.uv_px - c).dot(nrm)) < 2.0)
      EXPECT_LT(rad_to_deg(undirected_angle_distance(p.theta_image_rad, t)), 5.0);
  (void)on_edge;
}

TEST(DecodeVariants, CrossValidationScoresEachAndDecodesEachFoldWithItsPick) {
  std::vector<Session> sessions;
  for (int k = 0; k < 3; ++k)
    sessions.push_back(synth::to_session(synth::synthetic_set(5, 40 + k), k));
  LearnConfig c;
  c.epochs = 1;
  c.batch_size = 5;
  // Two label sigmas: one net each, picked together with the decoding on the validation session.
  const auto r = cross_validate(sessions, 3, c, {}, {}, CrossValidationSearch{{1.5, 4.0}, {}});
  const auto variants = decode_variants({1.5, 4.0});
  ASSERT_EQ(r.variants.size(), variants.size());
  EXPECT_EQ(variants.front().peak_min_distance_px, 3.0);
  EXPECT_EQ(variants.front().angle_source, AngleSource::kNet);
  EXPECT_FALSE(variants.front().test_time_flips);
  EXPECT_EQ(variants.front().heatmap_sigma_px, 1.5);
  EXPECT_EQ(variants.back().heatmap_sigma_px, 4.0);
  EXPECT_EQ(variants.front().rank, PeakRanking::kHitMass);
  // Per sigma: (nms 3, 6, 10 by hit mass + coverage) x (net, edge angle) x (without, with flips).
  EXPECT_EQ(variants.size(), 32u);
  EXPECT_EQ(variants.front().name, "s1.5_nms3_net");
  EXPECT_EQ(variants[3].name, "s1.5_cov_net");
  EXPECT_EQ(variants[3].rank, PeakRanking::kCoverage);
  ASSERT_EQ(r.variant_pooled.size(), variants.size());
  EXPECT_EQ(r.heatmap_selected.frames, 15);
  // The variant with the trained config's decoding (first sigma) gives the plain heatmap rows.
  std::size_t same = variants.size();
  for (std::size_t v = 0; v < variants.size(); ++v)
    if (variants[v].heatmap_sigma_px == 1.5 &&
        variants[v].peak_min_distance_px == c.peak_min_distance_px &&
        variants[v].angle_source == c.angle_source && variants[v].rank == c.rank &&
        variants[v].test_time_flips == c.test_time_flips)
      same = v;
  ASSERT_LT(same, variants.size());
  EXPECT_EQ(r.variant_pooled[same].mean_px, r.heatmap.mean_px);
  EXPECT_EQ(r.variant_pooled[same].mean_angle_deg, r.heatmap.mean_angle_deg);
  EXPECT_EQ(r.variant_pooled[same].hit_rate, r.heatmap.hit_rate);
  int hits = 0, hits_deployable = 0;
  for (const auto& fold : r.folds) {
    ASSERT_EQ(fold.variant_val.size(), variants.size());
    ASSERT_GE(fold.selected, 0);
    ASSERT_LT(fold.selected, int(variants.size()));
    // The pick has the best validation score, and the first such one.
    for (std::size_t v = 0; v < variants.size(); ++v) {
      EXPECT_LE(selection_score(fold.variant_val[v]),
                selection_score(fold.variant_val[fold.selected]));
      if (int(v) < fold.selected)
        EXPECT_LT(selection_score(fold.variant_val[v]),
                  selection_score(fold.variant_val[fold.selected]));
    }
    hits += int(std::lround(fold.variant_test[fold.selected].hit_rate * 5));
    // The deployable pick: the first deployable variant with the best validation score.
    ASSERT_TRUE(variants[fold.selected_deployable].deployable());
    for (std::size_t v = 0; v < variants.size(); ++v)
      if (variants[v].deployable())
        EXPECT_LE(selection_score(fold.variant_val[v]),
                  selection_score(fold.variant_val[fold.selected_deployable]));
    hits_deployable += int(std::lround(fold.variant_test[fold.selected_deployable].hit_rate * 5));
    // Each budget's pick: the first variant it admits with the best validation score; the
    // "deployable" budget admits exactly the deployable() variants, flips included.
    ASSERT_EQ(fold.selected_budget.size(), r.budgets.size());
    EXPECT_EQ(fold.selected_budget[0], fold.selected_deployable);
    for (std::size_t b = 0; b < r.budgets.size(); ++b) {
      const int pick = fold.selected_budget[b];
      ASSERT_TRUE(r.budgets[b].admits(variants[pick]));
      for (std::size_t v = 0; v < variants.size(); ++v) {
        if (!r.budgets[b].admits(variants[v])) continue;
        EXPECT_LE(selection_score(fold.variant_val[v]), selection_score(fold.variant_val[pick]));
        if (int(v) < pick)
          EXPECT_LT(selection_score(fold.variant_val[v]), selection_score(fold.variant_val[pick]));
      }
    }
  }
  ASSERT_EQ(r.budgets.size(), 3u);
  EXPECT_EQ(r.budgets[0].name, "deployable");
  for (const auto& v : variants) {
    EXPECT_EQ(r.budgets[0].admits(v), v.deployable());
    EXPECT_EQ(r.budgets[1].admits(v), !v.test_time_flips);  // one net only in this run
  }
  // Flips are deployable with one net; an ensemble of two is not, and with flips it is in no
  // budget.
  DecodeVariant flips, two, two_flips;
  flips.test_time_flips = two_flips.test_time_flips = true;
  two.ensemble = two_flips.ensemble = 2;
  EXPECT_TRUE(flips.deployable());
  EXPECT_FALSE(two.deployable());
  EXPECT_TRUE(r.budgets[2].admits(two));
  for (const auto& b : r.budgets) EXPECT_FALSE(b.admits(two_flips));
  EXPECT_NEAR(r.heatmap_selected.hit_rate, hits / 15.0, 1e-12);
  EXPECT_NEAR(r.heatmap_selected_deployable.hit_rate, hits_deployable / 15.0, 1e-12);
}

TEST(DecodeVariants, HedgesAreScoredAndTheMeanErrorPickHasTheLeastValidationMeanError) {
  std::vector<Session> sessions;
  for (int k = 0; k < 3; ++k)
    sessions.push_back(synth::to_session(synth::synthetic_set(5, 50 + k), k));
  LearnConfig c;
  c.epochs = 1;
  c.batch_size = 5;
  CrossValidationSearch search;
  search.hedges = true;
  const auto r = cross_validate(sessions, 3, c, {}, {}, search);
  // 16 unhedged decodings, then 2 (flips or not) x 4 temperatures x 5 confidences hedged ones,
  // then 2 x 2 temperatures x 2 shrinkages toward the training mean.
  ASSERT_EQ(r.variants.size(), 16u + 40u + 8u);
  EXPECT_EQ(r.variants[16].name, "cov_edge_flips_hT0.5_c0.1");
  EXPECT_EQ(r.variants[55].name, "cov_edge_hT4_cAll");
  EXPECT_EQ(r.variants.back().name, "cov_edge_hT2_cAll_shrink0.5");
  EXPECT_TRUE(r.variants.back().hedged());
  EXPECT_EQ(r.variants.back().hedge_confidence, 2.0);
  EXPECT_EQ(r.variants.back().apply(c).hedge_temperature, 2.0);
  EXPECT_EQ(r.variants.back().apply(c).hedge_shrink, 0.5);
  double err_sum = 0;
  for (const auto& fold : r.folds) {
    // The hit-based picks stay among the unhedged decodings.
    EXPECT_FALSE(r.variants[fold.selected].hedged());
    EXPECT_FALSE(r.variants[fold.selected_deployable].hedged());
    // The mean-error pick: the first deployable variant with the least validation mean px.
    const int pick = fold.selected_mean_px;
    ASSERT_TRUE(r.variants[pick].deployable());
    for (std::size_t v = 0; v < r.variants.size(); ++v) {
      EXPECT_GE(fold.variant_val[v].mean_px, fold.variant_val[pick].mean_px);
      if (int(v) < pick) EXPECT_GT(fold.variant_val[v].mean_px, fold.variant_val[pick].mean_px);
    }
    err_sum += fold.variant_test[pick].mean_px * fold.variant_test[pick].frames;
  }
  // Pooled = the frames of each fold's pick (every frame has a proposal here).
  EXPECT_EQ(r.heatmap_selected_mean_px.frames, 15);
  EXPECT_NEAR(r.heatmap_selected_mean_px.mean_px, err_sum / 15.0, 1e-9);
}

// Tests of the texture statistics (sim/texture_stats.hpp) against independent references: pure
// sinusoids, white noise, a checkerboard, a parabola, stripes and hand-made contours.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/texture_stats.hpp"

namespace clearbag::sim {
namespace {

// 128 + 50 cos(2 pi (fx u + fy v)), fx and fy in cycles per pixel.
cv::Mat sinusoid(int w, int h, double fx, double fy) {
  cv::Mat g(h, w, CV_32F);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      g.at<float>(v, u) = static_cast<float>(128 + 50 * std::cos(2 * M_PI * (fx * u + fy * v)));
  return g;
}

TEST(TextureStats, SinusoidAboveHalfNyquistIsAllHighBandAndBelowIsNone) {
  // 64x36 like the data frames; frequencies on the DFT grid (k / 64, l / 36).
  EXPECT_NEAR(texture_sums(sinusoid(64, 36, 20.0 / 64, 0)).high_band_share(), 1.0, 1e-4);
  EXPECT_NEAR(texture_sums(sinusoid(64, 36, 12.0 / 64, 0)).high_band_share(), 0.0, 1e-4);
  // The band is a radius, not per axis: 0.1875 and 0.1944 each below 0.25, radius 0.27 above.
  EXPECT_NEAR(texture_sums(sinusoid(64, 36, 12.0 / 64, 7.0 / 36)).high_band_share(), 1.0, 1e-4);
  // A mix with equal amplitudes: half the energy above.
  cv::Mat mix = sinusoid(64, 36, 20.0 / 64, 0) + sinusoid(64, 36, 4.0 / 64, 0);
  EXPECT_NEAR(texture_sums(mix).high_band_share(), 0.5, 1e-4);
}

TEST(TextureStats, WhiteNoiseHighBandShareIsTheSpectrumOutsideTheQuarterCircle) {
  // White noise spreads its energy evenly over the frequency square [-0.5, 0.5]^2: the share above
  // radius 0.25 is the square's area outside that circle, 1 - pi / 16.
  cv::Mat g(256, 256, CV_32F);
  cv::RNG rng(7);
  rng.fill(g, cv::RNG::NORMAL, 128, 20);
  EXPECT_NEAR(texture_sums(g).high_band_share(), 1 - M_PI / 16, 0.01);
}

TEST(TextureStats, MeanAbsLaplacianOfKnownFrames) {
  // Checkerboard of 0 and 100: every pixel's four neighbours are the other colour, |L| = 400
  // (OpenCV's default reflect-101 border keeps the pattern at the frame's edge).
  cv::Mat board(36, 64, CV_8U);
  for (int v = 0; v < 36; ++v)
    for (int u = 0; u < 64; ++u) board.at<std::uint8_t>(v, u) = (u + v) % 2 ? 100 : 0;
  EXPECT_NEAR(texture_sums(grey_levels(board)).mean_abs_laplacian(), 400.0, 1e-9);
  // 0.5 (u^2 + v^2): Laplacian 2 wherever the kernel stays inside (the mask's interior).
  cv::Mat para(36, 64, CV_32F);
  for (int v = 0; v < 36; ++v)
    for (int u = 0; u < 64; ++u) para.at<float>(v, u) = 0.5f * (u * u + v * v) / 40.0f;
  cv::Mat inner = cv::Mat::zeros(36, 64, CV_8U);
  inner(cv::Rect(1, 1, 62, 34)).setTo(255);
  EXPECT_NEAR(texture_sums(para, inner).mean_abs_laplacian(), 2.0 / 40.0, 1e-4);
  // A flat frame has no detail at all.
  const auto flat = texture_sums(cv::Mat(36, 64, CV_32F, cv::Scalar(90)));
  EXPECT_EQ(flat.mean_abs_laplacian(), 0.0);
  EXPECT_EQ(flat.high_band_share(), 0.0);
}

TEST(TextureStats, RegionMaskKeepsOnlyTheRegionsPixels) {
  // Left half noise, right half flat: the right half's interior has no Laplacian and no energy.
  cv::Mat g(36, 64, CV_32F, cv::Scalar(120));
  cv::Mat left = g(cv::Rect(0, 0, 32, 36));
  cv::RNG rng(3);
  rng.fill(left, cv::RNG::NORMAL, 120, 15);
  cv::Mat right = cv::Mat::zeros(36, 64, CV_8U);
  right(cv::Rect(34, 0, 30, 36)).setTo(255);
  const auto r = texture_sums(g, right);
  EXPECT_EQ(r.pixels, 30 * 36);
  EXPECT_NEAR(r.mean_abs_laplacian(), 0.0, 1e-3);
  EXPECT_GT(texture_sums(g).mean_abs_laplacian(), 5.0);
  EXPECT_THROW(texture_sums(g, cv::Mat::zeros(10, 10, CV_8U)), InputError);
}

TEST(TextureStats, OrientationHistogramOfStripesAndItsDistance) {
  // Intensity varying along u only: every gradient points along u (bin 0); along v only: 90 deg
  // (bin 9). Same histograms are 0 apart, disjoint ones 1.
  const auto along_u = texture_sums(sinusoid(64, 36, 5.0 / 64, 0)).orientation_hist();
  const auto along_v = texture_sums(sinusoid(64, 36, 0, 5.0 / 36)).orientation_hist();
  EXPECT_NEAR(along_u[0], 1.0, 1e-6);
  EXPECT_NEAR(along_v[9], 1.0, 1e-6);
  EXPECT_NEAR(orientation_distance(along_u, along_u), 0.0, 1e-6);
  EXPECT_NEAR(orientation_distance(along_u, along_v), 1.0, 1e-6);
  // Diagonal stripes (fx = fy on a square frame): 45 degrees, bin 4, away from the frame's edge
  // (where the reflected border zeroes one derivative).
  cv::Mat inner = cv::Mat::zeros(64, 64, CV_8U);
  inner(cv::Rect(1, 1, 62, 62)).setTo(255);
  const auto diag = texture_sums(sinusoid(64, 64, 4.0 / 64, 4.0 / 64), inner).orientation_hist();
  EXPECT_NEAR(diag[4], 1.0, 1e-6);
  // Against cv::compareHist's Bhattacharyya on the same (normalised) histograms.
  OrientationHist a{}, b{};
  for (int k = 0; k < kOrientationBins; ++k) {
    a[k] = 1 + k;
    b[k] = 1 + (k * 7) % 5;
  }
  cv::Mat ma(1, kOrientationBins, CV_32F), mb(1, kOrientationBins, CV_32F);
  for (int k = 0; k < kOrientationBins; ++k) {
    ma.at<float>(k) = static_cast<float>(a[k]);
    mb.at<float>(k) = static_cast<float>(b[k]);
  }
  EXPECT_NEAR(orientation_distance(a, b), cv::compareHist(ma, mb, cv::HISTCMP_BHATTACHARYYA), 1e-5);
}

// Two frames of one scene (a sinusoid the noise estimate must ignore) with independent Gaussian
// noise of a known sigma in each: the estimate is that sigma, whatever the exposure offset between
// them, and with a twentieth of the pixels changed (something moved) it rises by less than a tenth
// (the median's quantile moves from 0.5 to 0.526 of the unchanged pixels: about 7 %).
TEST(TextureStats, FrameNoiseIsTheNoiseSigmaOfOneFrameAndIgnoresOffsetsAndMovedPixels) {
  const cv::Mat scene = sinusoid(64, 36, 3.0 / 64, 2.0 / 36);
  cv::RNG rng(7);
  auto noisy = [&](double sigma, double offset) {
    cv::Mat n(scene.size(), CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
    return cv::Mat(scene + n + offset);
  };
  const cv::Mat all(scene.size(), CV_8U, cv::Scalar(255));
  for (double sigma : {1.0, 2.5, 6.0}) {
    // 2304 pixels: the MAD's relative standard error is about 1.6 % here.
    EXPECT_NEAR(frame_noise_sd(noisy(sigma, 0), noisy(sigma, 0), all), sigma, 0.07 * sigma);
    EXPECT_NEAR(frame_noise_sd(noisy(sigma, 0), noisy(sigma, 12.0), all), sigma, 0.07 * sigma)
        << "an exposure offset between the frames is not noise";
  }
  cv::Mat moved = noisy(2.0, 0);
  moved(cv::Rect(0, 0, 64, 2)) += 80.0;  // 5.6 % of the pixels changed by a lot
  EXPECT_NEAR(frame_noise_sd(noisy(2.0, 0), moved, all), 2.0 * 1.07, 0.2);
  // Only the mask's pixels count: noise outside it does not.
  cv::Mat left = cv::Mat::zeros(scene.size(), CV_8U);
  left(cv::Rect(0, 0, 32, 36)).setTo(255);
  cv::Mat a = noisy(1.0, 0), b = noisy(1.0, 0);
  b(cv::Rect(32, 0, 32, 36)) += noisy(20.0, 0)(cv::Rect(32, 0, 32, 36));
  EXPECT_NEAR(frame_noise_sd(a, b, left), 1.0, 0.1);
}

TEST(TextureStats, FrameNoiseIsNotMeasuredOnARepeatedFrameOrTooFewPixelsAndNamesBadInput) {
  const cv::Mat scene = sinusoid(64, 36, 3.0 / 64, 0);
  const cv::Mat all(scene.size(), CV_8U, cv::Scalar(255));
  EXPECT_TRUE(std::isnan(frame_noise_sd(scene, scene.clone(), all))) << "a repeated frame";
  cv::Mat few = cv::Mat::zeros(scene.size(), CV_8U);
  few(cv::Rect(0, 0, 9, 11)).setTo(255);  // 99 pixels
  EXPECT_TRUE(std::isnan(frame_noise_sd(scene, scene + 1.0 + sinusoid(64, 36, 0.4, 0.3), few)));
  EXPECT_THROW(frame_noise_sd(scene, scene(cv::Rect(0, 0, 32, 36)).clone(), all), InputError);
  cv::Mat grey8;
  scene.convertTo(grey8, CV_8U);
  EXPECT_THROW(frame_noise_sd(grey8, grey8, all), InputError);
}

TEST(TextureStats, PipelineFrameIsTheResizedCentreQuarterAtAnySize) {
  cv::Mat full(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  full(cv::Rect(320, 180, 640, 360)).setTo(cv::Scalar(255, 255, 255));
  for (const cv::Size size : {cv::Size(64, 36), cv::Size(256, 144)}) {
    const cv::Mat d = to_pipeline_frame(full, size);
    EXPECT_EQ(d.size(), size);
    EXPECT_EQ(cv::countNonZero(d.reshape(1) == 255), size.area() * 3);
  }
  // Linear resize by 10 samples the full frame's pixels 10 k + 4 and 10 k + 5: a column pattern
  // with only those columns bright reads 255 everywhere, and pure noise comes out at half its
  // standard deviation (the mean of 2 x 2 pixels).
  cv::Mat cols(720, 1280, CV_8UC1, cv::Scalar(0));
  for (int u = 320; u < 960; u += 10) cols.colRange(u + 4, u + 6).setTo(255);
  EXPECT_EQ(cv::countNonZero(to_pipeline_frame(cols, {64, 36}) == 255), 64 * 36);
  cv::Mat noise(720, 1280, CV_32F);
  cv::RNG rng(11);
  rng.fill(noise, cv::RNG::NORMAL, 0, 8);
  cv::Scalar m, sd;
  cv::meanStdDev(to_pipeline_frame(noise, {64, 36}), m, sd);
  EXPECT_NEAR(sd[0], 4.0, 0.25);
}

TEST(TextureStats, PlannerViewCountsLongContoursTheirBallDistanceTheOutlineAndTheBallsSize) {
  // At 64x36 (px_scale 0.1 of 1280x720): a 30x10 px rectangle (perimeter 80 px = 800 reference
  // px) on the outline band, 3 ball radii from the ball; a 4x4 square (160 reference px) too short.
  PlannerViewInput in;
  in.px_scale = 0.1;
  in.contours = {{{10, 5}, {40, 5}, {40, 15}, {10, 15}}, {{50, 20}, {54, 20}, {54, 24}, {50, 24}}};
  in.perimeters_px = {80, 16};
  in.centroids_px = {{25, 10}, {52, 22}};
  in.has_ball = true;
  in.ball_centre_px = {25, 25};
  in.ball_radius_px = 5;
  in.outline_band = cv::Mat::zeros(36, 64, CV_8U);
  in.outline_band(cv::Rect(10, 5, 31, 1)).setTo(255);  // the top side: 2 of the 4 points
  in.edges = cv::Mat::zeros(36, 64, CV_8U);
  in.edges(cv::Rect(0, 0, 64, 9)).setTo(255);
  PlannerViewSums s = planner_view_sums(in);
  EXPECT_EQ(s.long_contours, 1);
  EXPECT_NEAR(s.mean_length_ref_px(), 800.0, 1e-9);
  EXPECT_NEAR(s.mean_ball_distance_radii(), 3.0, 1e-9);
  EXPECT_NEAR(s.outline_share(), 1.0, 1e-9);
  EXPECT_NEAR(s.edge_density(), 0.25, 1e-9);
  EXPECT_NEAR(s.mean_ball_radius_ref_px(), 50.0, 1e-9) << "5 px at px_scale 0.1";
  // Pooled with a frame without a ball or outline: those means stay over the frames that have them.
  PlannerViewInput none = in;
  none.has_ball = false;
  none.outline_band.release();
  s += planner_view_sums(none);
  EXPECT_EQ(s.frames, 2);
  EXPECT_NEAR(s.long_contours_per_frame(), 1.0, 1e-9);
  EXPECT_NEAR(s.mean_ball_distance_radii(), 3.0, 1e-9);
  EXPECT_NEAR(s.outline_share(), 1.0, 1e-9);
  EXPECT_NEAR(s.mean_ball_radius_ref_px(), 50.0, 1e-9) << "over the frames with a ball";
  in.perimeters_px.pop_back();
  EXPECT_THROW(planner_view_sums(in), InputError);
}

}  // namespace
}  // namespace clearbag::sim

#pragma once
// Synthetic labelled frames for the learn tests (no real data needed): a textured green mat, an
// orange ball, and a grasp label on a dark "crease" line next to the ball.
#include <opencv2/imgproc.hpp>
#include <random>

#include "clearbag/core/angles.hpp"
#include "clearbag/learn/trainer.hpp"

namespace clearbag::learn::synth {

inline LabelledSet synthetic_set(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(8, 56), V(6, 30), T(0, 180);
  cv::RNG cv_rng(seed);
  LabelledSet set;
  for (int i = 0; i < n; ++i) {
    NetFrame f;
    f.color_bgr = cv::Mat(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(60, 140, 60));
    cv::Mat noise(kNetHeight, kNetWidth, CV_8UC3);
    // A local generator: cv::randu draws from OpenCV's process-wide cv::theRNG(), which made each
    // set depend on what the process had drawn before (and the overfit tests on the test order).
    cv_rng.fill(noise, cv::RNG::UNIFORM, 0, 30);
    f.color_bgr += noise;
    f.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
    for (int v = 0; v < kNetHeight; v += 2)
      for (int u = 0; u < kNetWidth; u += 3) f.depth_m.at<float>(v, u) = 0.62f;
    GraspLabel l{std::round(U(rng)), std::round(V(rng)), std::round(T(rng))};
    const double t = deg_to_rad(l.theta_deg);
    const cv::Point2d d(std::cos(t) * 5, -std::sin(t) * 5);
    const cv::Point2d c(l.u_px, l.v_px);
    cv::line(f.color_bgr, c - d, c + d, cv::Scalar(230, 230, 230), 1);
    cv::circle(f.color_bgr, c + cv::Point2d(-d.y, d.x) * 0.5, 2, cv::Scalar(0, 130, 255), -1);
    set.frames.push_back(f);
    set.labels.push_back(l);
  }
  set.sessions = {0};
  return set;
}

inline Session to_session(const LabelledSet& set, int index) {
  Session s;
  s.index = index;
  for (std::size_t i = 0; i < set.frames.size(); ++i) {
    RgbdFrame f;
    f.color_bgr = set.frames[i].color_bgr;
    f.depth_m = set.frames[i].depth_m;
    s.frames.push_back(f);
    s.labels.push_back(set.labels[i]);
  }
  return s;
}

}  // namespace clearbag::learn::synth

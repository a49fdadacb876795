// Augmentations keep labels right: a labelled point and angle drawn on the image move with it.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"
#include "clearbag/learn/augment.hpp"

using namespace clearbag;
using namespace clearbag::learn;

namespace {
// Black frame with the label drawn on it: a white line through the point at the angle
// (direction (cos θ, -sin θ) on screen), and the point itself in pure red.
LabelledFrame drawn(const GraspLabel& l) {
  LabelledFrame f;
  f.frame.color_bgr = cv::Mat(kNetHeight, kNetWidth, CV_8UC3, cv::Scalar(0, 0, 0));
  f.frame.depth_m = cv::Mat(kNetHeight, kNetWidth, CV_32FC1, cv::Scalar(0.f));
  const double t = deg_to_rad(l.theta_deg);
  for (double s = -8; s <= 8; s += 0.05) {
    const int u = int(std::lround(l.u_px + s * std::cos(t))),
              v = int(std::lround(l.v_px - s * std::sin(t)));
    if (u >= 0 && v >= 0 && u < kNetWidth && v < kNetHeight)
      f.frame.color_bgr.at<cv::Vec3b>(v, u) = {255, 255, 255};
  }
  f.frame.color_bgr.at<cv::Vec3b>(int(l.v_px), int(l.u_px)) = {0, 0, 255};
  f.frame.depth_m.at<float>(int(l.v_px), int(l.u_px)) = 0.5f;
  f.label = l;
  return f;
}

// Where the red point is, and what fraction of the white line the label predicts is really there.
cv::Point red_point(const LabelledFrame& f) {
  for (int v = 0; v < f.frame.color_bgr.rows; ++v)
    for (int u = 0; u < f.frame.color_bgr.cols; ++u)
      if (const cv::Vec3b c = f.frame.color_bgr.at<cv::Vec3b>(v, u);
          c[2] - c[0] > 100 && c[1] < 100)
        return {u, v};
  return {-1, -1};
}
double line_agreement(const LabelledFrame& f, double theta_deg) {
  const double t = deg_to_rad(theta_deg);
  int on = 0, total = 0;
  for (double s = -7; s <= 7; s += 0.5) {
    if (std::abs(s) < 1) continue;
    const int u = int(std::lround(f.label.u_px + s * std::cos(t))),
              v = int(std::lround(f.label.v_px - s * std::sin(t)));
    if (u < 0 || v < 0 || u >= kNetWidth || v >= kNetHeight) continue;
    ++total;
    if (f.frame.color_bgr.at<cv::Vec3b>(v, u)[0] > 128) ++on;  // white stays > 128 under jitter
  }
  return total ? double(on) / total : 0.0;
}

void expect_label_follows(const LabelledFrame& out, const std::string& what,
                          bool check_depth = true) {
  const cv::Point p = red_point(out);
  EXPECT_EQ(p.x, int(out.label.u_px)) << what;
  EXPECT_EQ(p.y, int(out.label.v_px)) << what;
  EXPECT_GT(line_agreement(out, out.label.theta_deg), 0.9)
      << what << " theta " << out.label.theta_deg;
  EXPECT_GE(out.label.theta_deg, 0.0);
  EXPECT_LT(out.label.theta_deg, 180.0);
  if (check_depth)
    EXPECT_EQ(out.frame.depth_m.at<float>(int(out.label.v_px), int(out.label.u_px)), 0.5f) << what;
}
}  // namespace

TEST(Augment, DrawnLabelCheckDetectsAWrongAngle) {
  // The check itself can fail: the unmapped angle of a mirrored 30° line does not match.
  const auto f = flip_horizontal(drawn({20, 10, 30}));
  EXPECT_LT(line_agreement(f, 30), 0.5);
  EXPECT_GT(line_agreement(f, 150), 0.9);
}

TEST(Augment, FlipsAndHalfTurnMoveThePointAndMapTheAngle) {
  for (double theta : {0.0, 30.0, 90.0, 135.0, 172.0}) {
    const auto in = drawn({20, 11, theta});
    expect_label_follows(in, "identity");
    const auto h = flip_horizontal(in);
    EXPECT_DOUBLE_EQ(h.label.u_px, 43);
    expect_label_follows(h, "horizontal flip");
    const auto v = flip_vertical(in);
    EXPECT_DOUBLE_EQ(v.label.v_px, 24);
    expect_label_follows(v, "vertical flip");
    const auto r = rotate_180(in);
    EXPECT_DOUBLE_EQ(r.label.theta_deg, theta);
    expect_label_follows(r, "half turn");
    // A half turn is both flips.
    EXPECT_EQ(cv::norm(r.frame.color_bgr, flip_vertical(h).frame.color_bgr, cv::NORM_INF), 0.0);
  }
}

TEST(Augment, ShiftMovesPointAndKeepsAngle) {
  const auto in = drawn({30, 15, 60});
  const auto s = shift(in, 3, -2);
  EXPECT_DOUBLE_EQ(s.label.u_px, 33);
  EXPECT_DOUBLE_EQ(s.label.v_px, 13);
  expect_label_follows(s, "shift");
  // Depth entering at the border has no reading; colour repeats the edge.
  EXPECT_EQ(s.frame.depth_m.at<float>(35, 0), 0.f);
}

TEST(Augment, ColourJitterAndDepthDropoutKeepTheLabel) {
  auto in = drawn({30, 15, 60});
  in.frame.depth_m.setTo(0.6f);
  const auto c = color_jitter(in, 0.05, 0.9, {1.0, 0.95, 1.05});
  EXPECT_EQ(c.label.u_px, in.label.u_px);
  EXPECT_EQ(c.label.theta_deg, in.label.theta_deg);
  EXPECT_GT(cv::norm(c.frame.color_bgr, in.frame.color_bgr, cv::NORM_L1), 0.0);
  // Black pixel: ((0 - 128) * 0.9 + 128 + 12.75) * gain
  EXPECT_EQ(c.frame.color_bgr.at<cv::Vec3b>(0, 0)[0],
            cv::saturate_cast<uchar>((-128 * 0.9 + 128 + 12.75) * 1.0));
  std::mt19937 rng(3);
  const auto d = depth_dropout(in, 0.25, rng);
  const double kept = cv::countNonZero(d.frame.depth_m) / double(kNetWidth * kNetHeight);
  EXPECT_NEAR(kept, 0.75, 0.05);
  EXPECT_EQ(d.label.v_px, in.label.v_px);
}

TEST(Augment, RandomAugmentIsDeterministicPerSeedAndKeepsLabelsRight) {
  const auto in = drawn({25, 17, 40});
  std::mt19937 a(11), b(11);
  for (int i = 0; i < 20; ++i) {
    const auto x = random_augment(in, a, 3), y = random_augment(in, b, 3);
    EXPECT_EQ(cv::norm(x.frame.color_bgr, y.frame.color_bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(x.label.u_px, y.label.u_px);
    // Flips, shift and jitter together: the point and line still follow (depth may be dropped).
    expect_label_follows(x, "random draw " + std::to_string(i), false);
  }
}

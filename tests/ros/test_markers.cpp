// rviz markers: what is drawn, in the base frame, and nothing stale.
#include <gtest/gtest.h>

#include <cmath>

#include "clearbag/ros/markers.hpp"

namespace cr = clearbag::ros;
using visualization_msgs::Marker;

namespace {
clearbag::GraspProposal proposal(double x, double y, double theta, bool with_pose = true) {
  clearbag::GraspProposal p;
  if (with_pose) {
    clearbag::GraspPose g;
    g.p_WG << x, y, -0.015;
    g.theta_rad = theta;
    p.pose = g;
  }
  return p;
}
}  // namespace

TEST(Markers, ProposalsAreGraspLinesAlongTheirYawAndPoselessOnesAreSkipped) {
  const auto a = cr::proposal_markers(
      {proposal(0.5, 0.1, 0.3), proposal(0, 0, 0, false), proposal(0.6, 0.0, 1.2)}, "base", 3.0);
  ASSERT_EQ(a.markers.size(), 1u + 2 * 2);  // DELETEALL, then line + sphere per posed proposal
  EXPECT_EQ(a.markers[0].action, Marker::DELETEALL);
  const Marker& line = a.markers[1];
  EXPECT_EQ(line.type, Marker::LINE_LIST);
  EXPECT_EQ(line.header.frame_id, "base");
  ASSERT_EQ(line.points.size(), 2u);
  const double dx = line.points[1].x - line.points[0].x, dy = line.points[1].y - line.points[0].y;
  EXPECT_NEAR(std::hypot(dx, dy), cr::kGraspLineM, 1e-12);
  EXPECT_NEAR(std::atan2(dy, dx), 0.3, 1e-12);
  EXPECT_NEAR(0.5 * (line.points[0].x + line.points[1].x), 0.5, 1e-12);
  EXPECT_EQ(a.markers[4].type, Marker::SPHERE);
  EXPECT_NEAR(a.markers[4].pose.position.x, 0.6, 1e-12);
}

TEST(Markers, ControlShowsEveryClusterTheDecisionAndTheCell) {
  clearbag::control::DenoiserConfig dc;
  dc.early_min_count = 5;
  clearbag::control::Denoiser d(dc);
  double t = 0.0;
  for (int i = 0; i < 6; ++i) d.add(*proposal(0.5 + 0.001 * i, 0.1, 0.3).pose, t += 0.1);
  for (int i = 0; i < 2; ++i) d.add(*proposal(0.7, -0.1 + 0.001 * i, 1.0).pose, t += 0.1);
  const clearbag::control::RobotCell cell;
  const auto a = cr::control_markers(d, cell, "base", t);
  std::size_t clusters = 0, points = 0, decision = 0, box_edges = 0;
  for (const auto& m : a.markers) {
    if (m.action == Marker::DELETEALL) continue;
    if (m.ns == "clusters") ++clusters, points += m.points.size();
    if (m.ns == "decision") ++decision;
    if (m.ns == "cell" && m.type == Marker::LINE_LIST) box_edges = m.points.size() / 2;
  }
  EXPECT_EQ(clusters, d.clusters().size());
  EXPECT_EQ(points, 8u);
  ASSERT_TRUE(d.decision());
  EXPECT_EQ(decision, 2u);  // its grasp line and sphere
  EXPECT_EQ(box_edges, 12u);
}

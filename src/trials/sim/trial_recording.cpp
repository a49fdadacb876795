// Recordings of simulated trials: images of the perception and the strip of the grasp.
#include "clearbag/trials/trial_recording.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#ifdef CLEARBAG_HAVE_VIDEOIO
#include <opencv2/videoio.hpp>
#endif

#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "clearbag/vision/overlay.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

namespace {

cv::Mat overlay_for(GraspPlanner& planner, const PerceptionResult& p) {
  if (!p.last_frame) return {};
  if (auto* classical = dynamic_cast<vision::ClassicalPlannerBase*>(&planner))
    return vision::draw_overlay(p.last_frame->color_bgr, classical->last_detection());
  return vision::draw_proposals_overlay(p.last_frame->color_bgr, p.last_plan, 90.0);
}

cv::Mat tile_strip(const std::vector<cv::Mat>& tiles, int per_row) {
  if (tiles.empty()) return {};
  const int w = tiles[0].cols, h = tiles[0].rows;
  const int rows = (static_cast<int>(tiles.size()) + per_row - 1) / per_row;
  cv::Mat strip(rows * h, std::min<int>(per_row, tiles.size()) * w, CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(strip(cv::Rect((i % per_row) * w, (i / per_row) * h, w, h)));
  return strip;
}

}  // namespace

cv::Mat draw_clusters_plot(const PerceptionResult& p, int size_px) {
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  if (p.window.empty()) {
    cv::putText(img, "no proposals", {20, size_px / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 1,
                cv::LINE_AA);
    return img;
  }
  // Extent: all points, at least 10 cm wide, square.
  Eigen::Vector2d lo = p.window[0].first.p_WG.head<2>(), hi = lo;
  for (const auto& [g, t] : p.window)
    lo = lo.cwiseMin(g.p_WG.head<2>()), hi = hi.cwiseMax(g.p_WG.head<2>());
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  const double span = std::max(0.10, 1.2 * (hi - lo).maxCoeff());
  const int margin = 50;
  const double s = (size_px - 2 * margin) / span;
  auto px = [&](const Eigen::Vector3d& q) {
    // x_W to the right, y_W up.
    return cv::Point(static_cast<int>(size_px / 2 + s * (q.x() - mid.x())),
                     static_cast<int>(size_px / 2 - s * (q.y() - mid.y())));
  };
  const cv::Scalar palette[] = {{40, 39, 214},  {180, 119, 31},  {44, 160, 44},
                                {14, 127, 255}, {189, 103, 148}, {75, 86, 140}};
  std::vector<int> cluster_of(p.window.size(), -1);
  for (std::size_t c = 0; c < p.clusters.size(); ++c)
    for (int m : p.clusters[c].members)
      if (m >= 0 && m < static_cast<int>(cluster_of.size())) cluster_of[m] = static_cast<int>(c);
  for (std::size_t i = 0; i < p.window.size(); ++i) {
    const int c = cluster_of[i];
    const cv::Scalar col = c < 0 ? cv::Scalar(160, 160, 160) : c < 5 ? palette[c] : palette[5];
    cv::circle(img, px(p.window[i].first.p_WG), 3, col, cv::FILLED, cv::LINE_AA);
  }
  // 1 cm scale bar and axes labels.
  cv::line(img, {margin, size_px - 25}, {margin + static_cast<int>(s * 0.01), size_px - 25},
           {0, 0, 0}, 2);
  cv::putText(img, "1 cm", {margin, size_px - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::putText(img,
              "de-noiser window in W (x right, y up): " + std::to_string(p.window.size()) +
                  " proposals, " + std::to_string(p.clusters.size()) + " clusters",
              {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  if (p.decision) {
    const auto& g = p.decision->cluster.pose;
    const cv::Point c = px(g.p_WG);
    const Eigen::Vector3d d(std::cos(g.theta_rad), std::sin(g.theta_rad), 0);
    cv::line(img, px(g.p_WG - 0.02 * d), px(g.p_WG + 0.02 * d), {200, 200, 0}, 2, cv::LINE_AA);
    cv::drawMarker(img, c, {0, 0, 0}, cv::MARKER_CROSS, 18, 2);
    // neighbour radius
    cv::circle(img, c, static_cast<int>(s * 0.01), {0, 0, 0}, 1, cv::LINE_AA);
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "decision: (%.3f, %.3f) m, theta %.0f deg, %d members (%.0f %%)%s", g.p_WG.x(),
                  g.p_WG.y(), g.theta_rad * 180 / M_PI, p.decision->cluster.size,
                  100 * p.decision->cluster.share, p.decision->early ? ", early" : "");
    cv::putText(img, buf, {10, 42}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  }
  return img;
}

void write_perception_images(const std::string& dir, GraspPlanner& planner,
                             const PerceptionResult& perception) {
  if (!perception.last_frame) return;
  cv::imwrite((fs::path(dir) / "frame.png").string(), perception.last_frame->color_bgr);
  const cv::Mat ov = overlay_for(planner, perception);
  if (!ov.empty()) cv::imwrite((fs::path(dir) / "overlay.png").string(), ov);
  cv::imwrite((fs::path(dir) / "clusters.png").string(), draw_clusters_plot(perception));
}

StripRecorder::StripRecorder(const sim::World& world, sim::Renderer& renderer,
                             const TrialRecording& recording, std::uint64_t seed)
    : world_(world),
      renderer_(renderer),
      rec_(recording),
      seed_(seed),
      next_tile_s_(world.time_s()) {}

void StripRecorder::operator()(const control::ExecutorCommand& cmd, const JointState&) {
  if (world_.time_s() + 1e-9 < next_tile_s_) return;
  const auto r0 = std::chrono::steady_clock::now();
  cv::Mat img = renderer_.render(seed_ * 1000003 + 999).color_bgr, tile;
  cv::resize(img, tile, {rec_.strip_width_px, rec_.strip_width_px * img.rows / img.cols}, 0, 0,
             cv::INTER_AREA);
  char buf[64];
  std::snprintf(buf, sizeof buf, "t=%.1f s %s", world_.time_s(), control::to_string(cmd.phase));
  cv::putText(tile, buf, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  tiles_.push_back(tile);
  next_tile_s_ += rec_.strip_period_s;
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
}

void StripRecorder::write() const {
  if (tiles_.empty()) return;
  cv::imwrite((fs::path(rec_.dir) / "strip.png").string(), tile_strip(tiles_, 6));
#ifdef CLEARBAG_HAVE_VIDEOIO
  cv::VideoWriter video((fs::path(rec_.dir) / "grasp.avi").string(),
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4.0, tiles_[0].size());
  if (video.isOpened())
    for (const auto& tile : tiles_) video.write(tile);
#endif
}

}  // namespace clearbag::trials

#include "clearbag/io/grasp_planner.hpp"

#include <cmath>

namespace clearbag {

void map_proposals_to_world(const RgbdFrame& frame, std::vector<GraspProposal>& proposals) {
  if (!frame.camera_model) return;
  const CameraModel& cam = *frame.camera_model;
  for (GraspProposal& p : proposals) {
    // A valid depth reading fixes x, y through perspective (a raised crease seen by a tilted
    // camera); the grasp is always at grasp height, so z comes from the model's plane.
    std::optional<double> depth;
    const int u = static_cast<int>(std::lround(p.uv_px.x()));
    const int v = static_cast<int>(std::lround(p.uv_px.y()));
    if (frame.has_depth() && u >= 0 && v >= 0 && u < frame.depth_m.cols && v < frame.depth_m.rows) {
      const float d = frame.depth_m.at<float>(v, u);
      if (d > 0.f) depth = d;
    }
    auto p_W = cam.pixel_to_world(p.uv_px, depth);
    if (!p_W) p_W = cam.pixel_to_world(p.uv_px);
    if (!p_W) continue;
    GraspPose pose;
    pose.p_WG = *p_W;
    pose.p_WG.z() = cam.grasp_z_m();
    pose.theta_rad = cam.image_angle_to_yaw(p.uv_px, p.theta_image_rad);
    if (!std::isfinite(pose.theta_rad)) continue;
    p.pose = pose;
  }
}

}  // namespace clearbag

#include "clearbag/ros/markers.hpp"

#include <cmath>

namespace clearbag::ros {
namespace {

visualization_msgs::Marker base(const std::string& ns, int id, int type,
                                const std::string& frame_id, double stamp_s) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = ::ros::Time(std::max(0.0, stamp_s));
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  return m;
}
visualization_msgs::Marker delete_all(const std::string& ns, const std::string& frame_id,
                                      double stamp_s) {
  visualization_msgs::Marker m = base(ns, 0, visualization_msgs::Marker::SPHERE, frame_id, stamp_s);
  m.action = visualization_msgs::Marker::DELETEALL;
  return m;
}
geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  return q;
}
void colour(visualization_msgs::Marker& m, float r, float g, float b, float a) {
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
}
bool finite(const GraspPose& g) { return g.p_WG.allFinite() && std::isfinite(g.theta_rad); }

// The grasp line through p_WG at yaw theta (LINE_LIST of one segment), and a sphere at p_WG.
void add_grasp(visualization_msgs::MarkerArray& out, const std::string& ns, int id,
               const GraspPose& g, double sphere_m, float r, float gr, float b, float a,
               const std::string& frame_id, double stamp_s) {
  const Eigen::Vector3d d(std::cos(g.theta_rad), std::sin(g.theta_rad), 0.0);
  visualization_msgs::Marker line =
      base(ns, 2 * id, visualization_msgs::Marker::LINE_LIST, frame_id, stamp_s);
  line.scale.x = 0.004;
  line.points = {point(g.p_WG - 0.5 * kGraspLineM * d), point(g.p_WG + 0.5 * kGraspLineM * d)};
  colour(line, r, gr, b, a);
  visualization_msgs::Marker dot =
      base(ns, 2 * id + 1, visualization_msgs::Marker::SPHERE, frame_id, stamp_s);
  dot.pose.position = point(g.p_WG);
  dot.scale.x = dot.scale.y = dot.scale.z = sphere_m;
  colour(dot, r, gr, b, a);
  out.markers.push_back(line);
  out.markers.push_back(dot);
}
}  // namespace

visualization_msgs::MarkerArray proposal_markers(const std::vector<GraspProposal>& proposals,
                                                 const std::string& frame_id, double stamp_s) {
  visualization_msgs::MarkerArray out;
  out.markers.push_back(delete_all("proposals", frame_id, stamp_s));
  int rank = 0;
  for (const auto& p : proposals) {
    if (!p.pose || !finite(*p.pose)) continue;
    const float a = static_cast<float>(std::max(0.25, 1.0 - 0.2 * rank));
    if (rank == 0)
      add_grasp(out, "proposals", rank, *p.pose, 0.012, 0.1f, 0.9f, 0.1f, a, frame_id, stamp_s);
    else
      add_grasp(out, "proposals", rank, *p.pose, 0.008, 1.0f, 0.6f, 0.0f, a, frame_id, stamp_s);
    ++rank;
  }
  return out;
}

visualization_msgs::MarkerArray control_markers(const control::Denoiser& denoiser,
                                                const control::RobotCell& cell,
                                                const std::string& frame_id, double stamp_s) {
  visualization_msgs::MarkerArray out;
  for (const char* ns : {"clusters", "decision", "cell"})
    out.markers.push_back(delete_all(ns, frame_id, stamp_s));
  static const float kColours[6][3] = {{0.1f, 0.5f, 1.0f}, {1.0f, 0.8f, 0.1f}, {0.7f, 0.3f, 1.0f},
                                       {0.2f, 0.9f, 0.9f}, {1.0f, 0.4f, 0.7f}, {0.6f, 0.6f, 0.6f}};
  const auto window = denoiser.window();
  const auto clusters = denoiser.clusters();
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    visualization_msgs::Marker m = base("clusters", static_cast<int>(c),
                                        visualization_msgs::Marker::SPHERE_LIST, frame_id, stamp_s);
    m.scale.x = m.scale.y = m.scale.z = 0.005;
    const float* k = kColours[std::min<std::size_t>(c, 5)];
    colour(m, k[0], k[1], k[2], 0.8f);
    for (int i : clusters[c].members)
      if (i >= 0 && i < static_cast<int>(window.size()) && window[i].first.p_WG.allFinite())
        m.points.push_back(point(window[i].first.p_WG));
    if (!m.points.empty()) out.markers.push_back(m);
  }
  if (denoiser.decision() && finite(denoiser.decision()->cluster.pose))
    add_grasp(out, "decision", 0, denoiser.decision()->cluster.pose, 0.02, 1.0f, 0.1f, 0.1f, 0.9f,
              frame_id, stamp_s);
  // The table top under the workspace box, and the box's twelve edges.
  const Eigen::Vector3d lo = cell.workspace.min_W, hi = cell.workspace.max_W;
  visualization_msgs::Marker table =
      base("cell", 0, visualization_msgs::Marker::CUBE, frame_id, stamp_s);
  table.pose.position = point(
      Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), cell.table_z_m - 0.005));
  table.scale.x = hi.x() - lo.x();
  table.scale.y = hi.y() - lo.y();
  table.scale.z = 0.01;
  colour(table, 0.55f, 0.5f, 0.45f, 0.5f);
  out.markers.push_back(table);
  visualization_msgs::Marker box =
      base("cell", 1, visualization_msgs::Marker::LINE_LIST, frame_id, stamp_s);
  box.scale.x = 0.003;
  colour(box, 0.8f, 0.8f, 0.8f, 0.6f);
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d a, b;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      a[axis] = lo[axis];
      b[axis] = hi[axis];
      a[u] = b[u] = (k & 1) ? hi[u] : lo[u];
      a[v] = b[v] = (k & 2) ? hi[v] : lo[v];
      box.points.push_back(point(a));
      box.points.push_back(point(b));
    }
  out.markers.push_back(box);
  return out;
}

}  // namespace clearbag::ros

#include "clearbag/sim/mjcf_builder.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "clearbag/sim/camera_setup.hpp"

namespace clearbag::sim {

namespace {

std::string v3(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << std::setprecision(10) << v.x() << " " << v.y() << " " << v.z();
  return os.str();
}

std::string quat_of(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream os;
  os << std::setprecision(12) << q.w() << " " << q.x() << " " << q.y() << " " << q.z();
  return os.str();
}

// Collision bits of one geom.
struct GeomBits {
  int contype = 0, conaffinity = 0;
};

// Whether MuJoCo's contype/conaffinity filter lets any geom of a meet any geom of b.
bool can_meet(const std::vector<GeomBits>& a, const std::vector<GeomBits>& b) {
  for (const auto& ga : a)
    for (const auto& gb : b)
      if ((ga.contype & gb.conaffinity) || (gb.contype & ga.conaffinity)) return true;
  return false;
}

using BodyBits = std::vector<std::pair<std::string, std::vector<GeomBits>>>;

// Joint armature [kg m^2]: the Sawyer's geared motors have a large reflected inertia; it also keeps
// the explicit velocity servo stable at dt = 1 ms.
constexpr double kArmArmature[7] = {0.4, 0.4, 0.2, 0.2, 0.05, 0.05, 0.05};

void write_collisions(std::ostringstream& x, const clearbag::LinkDescription& link) {
  using S = clearbag::CollisionPrimitive::Shape;
  for (const auto& c : link.collisions) {
    x << "<geom class=\"arm\" pos=\"" << v3(c.xyz) << "\" ";
    switch (c.shape) {
      case S::kSphere:
        x << "type=\"sphere\" size=\"" << c.size.x() << "\"";
        break;
      case S::kCylinder:
        x << "type=\"cylinder\" size=\"" << c.size.x() << " " << 0.5 * c.size.y() << "\"";
        break;
      case S::kBox:
        x << "type=\"box\" size=\"" << 0.5 * c.size.x() << " " << 0.5 * c.size.y() << " "
          << 0.5 * c.size.z() << "\"";
        break;
    }
    x << "/>\n";
  }
}

void write_inertial(std::ostringstream& x, const clearbag::LinkDescription& link) {
  if (link.mass_kg <= 0) return;
  const auto& I = link.inertia;  // ixx ixy ixz iyy iyz izz
  x << std::setprecision(10) << "<inertial pos=\"" << v3(link.com) << "\" mass=\"" << link.mass_kg
    << "\" fullinertia=\"" << I[0] << " " << I[3] << " " << I[5] << " " << I[1] << " " << I[2]
    << " " << I[4] << "\"/>\n";
}

void write_gripper(std::ostringstream& x, const clearbag::RobotDescription& robot,
                   const SimConfig& cfg, BodyBits& bodies) {
  const auto& g = kGripper;
  const double z_E = robot.X_HE.translation().z();
  const auto tip = tip_material_params(cfg.tips);
  // Housing between the flange and the fingers (visual and arm collisions).
  x << "<geom class=\"arm\" type=\"box\" size=\"0.03 0.05 0.03\" pos=\"0 0 0.045\" rgba=\"0.2 0.2 "
       "0.22 1\"/>\n";
  x << "<site name=\"tool\" pos=\"" << v3(robot.X_HE.translation()) << "\" quat=\""
    << quat_of(robot.X_HE.linear()) << "\" size=\"0.003\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const char* name = side == 0 ? "finger_l" : "finger_r";
    // At joint position 0 the pad face sits on the closing plane y_H = 0; the joint opens it.
    x << "<body name=\"" << name << "\" pos=\"0 " << s * 0.5 * g.pad_thickness_m << " " << z_E
      << "\">\n";
    x << "<joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << s << " 0\" range=\"0 "
      << 0.5 * g.max_opening_m << "\" armature=\"0.05\" damping=\"2\" limited=\"true\"/>\n";
    x << "<inertial pos=\"0 0 -0.03\" mass=\"0.03\" diaginertia=\"1e-5 1e-5 1e-5\"/>\n";
    // Finger bar up to the housing (visual only).
    const double bar_len = z_E - 0.5 * g.pad_height_m - 0.075;
    x << "<geom type=\"box\" contype=\"0\" conaffinity=\"0\" size=\"" << 0.5 * g.pad_width_m << " "
      << 0.5 * g.pad_thickness_m << " " << 0.5 * bar_len << "\" pos=\"0 " << s * 0.004 << " "
      << -0.5 * g.pad_height_m - 0.5 * bar_len << "\" rgba=\"0.3 0.3 0.32 1\"/>\n";
    // Pad face (meets the ball and the table) and sole (the end cap: meets film and table).
    const double face_h = g.pad_height_m - g.sole_thickness_m;
    const GeomBits pad{
        collision_bits::kFace,
        collision_bits::kBall | (cfg.capture.faces_push_seal ? collision_bits::kSeal : 0)};
    const GeomBits sole{collision_bits::kSole, collision_bits::kTile};
    bodies.push_back({name, {GeomBits{0, 0}, pad, sole}});
    x << "<geom name=\"pad_" << (side == 0 ? "l" : "r") << "\" class=\"pad\" type=\"box\" size=\""
      << 0.5 * g.pad_width_m << " " << 0.5 * g.pad_thickness_m << " " << 0.5 * face_h
      << "\" pos=\"0 0 " << -0.5 * g.sole_thickness_m << "\" contype=\"" << pad.contype
      << "\" conaffinity=\"" << pad.conaffinity << "\" friction=\"" << tip.friction
      << " 0.005 0.0001\" solref=\"" << tip.solref_timeconst_s << " 1\" solimp=\""
      << tip.solimp_dmin << " 0.99 0.001\"/>\n";
    x << "<geom name=\"sole_" << (side == 0 ? "l" : "r") << "\" class=\"pad\" type=\"box\" size=\""
      << 0.5 * g.pad_width_m << " " << 0.5 * g.pad_thickness_m << " " << 0.5 * g.sole_thickness_m
      << "\" pos=\"0 0 " << 0.5 * g.pad_height_m - 0.5 * g.sole_thickness_m << "\" contype=\""
      << sole.contype << "\" conaffinity=\"" << sole.conaffinity << "\" friction=\"" << tip.friction
      << " 0.005 0.0001\" solref=\"" << tip.solref_timeconst_s << " 1\" solimp=\""
      << tip.solimp_dmin << " 0.99 0.001\"/>\n";
    x << "</body>\n";
  }
}

}  // namespace

int BagLayout::index(int i, int j, FilmLayer layer) const {
  const int k = j * nodes_x + i;
  return layer == FilmLayer::kTop ? lut_top[k] : lut_bottom[k];
}

std::vector<int> BagLayout::border_ring() const {
  std::vector<int> ring;
  const int nx = nodes_x, ny = nodes_y;
  for (int i = 0; i < nx; ++i) ring.push_back(index(i, 0, FilmLayer::kBottom));
  for (int j = 1; j < ny; ++j) ring.push_back(index(nx - 1, j, FilmLayer::kBottom));
  for (int i = nx - 2; i >= 0; --i) ring.push_back(index(i, ny - 1, FilmLayer::kBottom));
  for (int j = ny - 2; j >= 1; --j) ring.push_back(index(0, j, FilmLayer::kBottom));
  return ring;
}

BagLayout make_bag_layout(const BagParams& p) {
  BagLayout L;
  L.nodes_x = p.nodes_x;
  L.nodes_y = p.nodes_y;
  L.pitch_x_m = p.size_x_m / (p.nodes_x - 1);
  L.pitch_y_m = p.size_y_m / (p.nodes_y - 1);
  L.lut_bottom.assign(p.nodes_x * p.nodes_y, -1);
  L.lut_top.assign(p.nodes_x * p.nodes_y, -1);
  const double r = p.particle_radius_m;
  // Reference heights: border and bottom on the table, the top layer lifted above a full-size ball
  // resting on the bottom layer. The links from the border up to the top layer are longer than
  // the film there; World::prepare tightens them to the film's length while the top layer drapes
  // over the ball (the ball never has to pass a gap between particles).
  const double top_z = 2 * r + 2 * p.ball_radius_m + r + 0.001;
  for (int layer = 0; layer < 2; ++layer) {
    for (int j = 0; j < p.nodes_y; ++j) {
      for (int i = 0; i < p.nodes_x; ++i) {
        const bool border = i == 0 || j == 0 || i == p.nodes_x - 1 || j == p.nodes_y - 1;
        if (border && layer == 1) {
          L.lut_top[j * p.nodes_x + i] = L.lut_bottom[j * p.nodes_x + i];
          continue;
        }
        BagLayout::Node n;
        n.i = i;
        n.j = j;
        n.layer = border ? FilmLayer::kBorder : (layer == 0 ? FilmLayer::kBottom : FilmLayer::kTop);
        n.zip = !border && j == p.nodes_y - 2;
        n.x_m = -0.5 * p.size_x_m + i * L.pitch_x_m;
        n.y_m = -0.5 * p.size_y_m + j * L.pitch_y_m;
        n.z0_m = n.layer == FilmLayer::kTop ? top_z : r;
        (layer == 0 ? L.lut_bottom : L.lut_top)[j * p.nodes_x + i] =
            static_cast<int>(L.nodes.size());
        L.nodes.push_back(n);
      }
    }
  }
  int n_zip = 0;
  for (const auto& n : L.nodes) n_zip += n.zip;
  const int n_plain = static_cast<int>(L.nodes.size()) - n_zip;
  for (auto& n : L.nodes) {
    n.mass_kg = n.zip ? p.mass_kg * p.zip_mass_fraction / std::max(n_zip, 1)
                      : p.mass_kg * (1.0 - p.zip_mass_fraction) / n_plain;
  }
  return L;
}

namespace {

// The file's parts, in MJCF order. `bodies` collects every body's geom bits for the exclusions.
void write_header(std::ostringstream& x, const SimConfig& cfg) {
  using namespace collision_bits;
  const auto& bp = cfg.bag_params;
  x << "<mujoco model=\"clearbag_world\">\n";
  x << "<compiler angle=\"radian\" autolimits=\"true\" balanceinertia=\"true\"/>\n";
  x << "<option timestep=\"" << cfg.timestep_s << "\" solver=\"CG\" iterations=\""
    << cfg.solver_iterations
    << "\" tolerance=\"1e-8\" integrator=\"Euler\" cone=\"pyramidal\" jacobian=\"sparse\" "
       "noslip_iterations=\"0\"/>\n";
  x << "<size nconmax=\"1500\" njmax=\"4000\" nstack=\"3000000\"/>\n";
  x << "<statistic extent=\"1\" center=\"0.5 0.1 0\"/>\n";
  x << "<visual><global offwidth=\"" << cfg.camera.width_px << "\" offheight=\""
    << cfg.camera.height_px << "\"/><quality shadowsize=\"2048\" offsamples=\"0\"/>"
    << "<map znear=\"" << cfg.camera.znear_m << "\" zfar=\"" << cfg.camera.zfar_m
    << "\"/><headlight ambient=\"0.15 0.15 0.15\" diffuse=\"0.2 0.2 0.2\" specular=\"0 0 "
       "0\"/></visual>\n";
  x << "<default>\n"
    << " <default class=\"arm\"><geom contype=\"" << kArm << "\" conaffinity=\"" << kTable
    << "\" rgba=\"0.75 0.1 0.1 1\" group=\"1\"/></default>\n"
    << " <default class=\"pad\"><geom priority=\"2\" rgba=\"0.15 0.15 0.15 1\" "
       "condim=\"3\"/></default>\n"
    << " <default class=\"film\"><geom type=\"sphere\" size=\"" << bp.particle_radius_m
    << "\" friction=\"" << bp.film_friction
    << " 0.001 0.0001\" solref=\"0.004 1\" solimp=\"0.9 0.99 0.001\" condim=\"3\" group=\"3\" "
       "rgba=\"0.9 0.9 0.95 0.3\"/>"
    << "<joint type=\"slide\" damping=\"" << bp.film_damping_n_s_m << "\" armature=\"0.00002\"/>"
    << "<site size=\"0.001\" group=\"5\"/></default>\n"
    << "</default>\n";
  x << "<asset><texture name=\"sky\" type=\"skybox\" builtin=\"flat\" rgb1=\"0.3 0.3 0.3\" "
       "rgb2=\"0.3 0.3 0.3\" width=\"8\" height=\"8\"/>"
       "<material name=\"mat\" rgba=\"0.13 0.37 0.33 1\" specular=\"0.1\" shininess=\"0.1\"/>"
       "<material name=\"table\" rgba=\"0.55 0.5 0.45 1\"/>"
       "<material name=\"ball\" rgba=\"1 0.42 0.15 1\" emission=\"0.4\" specular=\"0.3\" "
       "shininess=\"0.3\"/>"
       "</asset>\n";
}

// The world body's fixed parts: lights, the table and its mat, the camera.
void write_scene(std::ostringstream& x, const SimConfig& cfg, BodyBits& bodies) {
  using namespace collision_bits;
  const auto& bp = cfg.bag_params;
  const double zt = cfg.table_z_m;
  x << "<worldbody>\n";
  // Lights: one key light with shadow, two fills.
  x << "<light name=\"key\" pos=\"0.8 -0.2 1.6\" dir=\"-0.2 0.2 -1\" diffuse=\"0.7 0.7 0.7\" "
       "specular=\"0.3 0.3 0.3\" castshadow=\"true\"/>\n"
       "<light name=\"fill0\" pos=\"0.2 0.6 1.4\" dir=\"0.2 -0.3 -1\" diffuse=\"0.3 0.3 0.3\" "
       "specular=\"0.1 0.1 0.1\" castshadow=\"false\"/>\n"
       "<light name=\"fill1\" pos=\"0.6 -0.6 1.2\" dir=\"0 0.4 -1\" diffuse=\"0.25 0.25 0.25\" "
       "specular=\"0 0 0\" castshadow=\"false\"/>\n";
  const int kTableAffinity = kFilmTop | kFilmBottom | kSole | kFace | kBall;
  // Table (priority 1: its friction wins over the film's) and the green mat on it.
  x << "<geom name=\"table\" type=\"box\" size=\"0.5 0.6 0.02\" pos=\"0.6 0.1 " << zt - 0.02
    << "\" material=\"table\" contype=\"" << kTable << "\" conaffinity=\"" << kTableAffinity
    << "\" priority=\"1\" friction=\"" << bp.film_friction
    << " 0.005 0.0001\" solref=\"0.004 1\" solimp=\"0.9 0.99 0.001\"/>\n";
  bodies.push_back({"world", {GeomBits{kTable, kTableAffinity}, GeomBits{0, 0}}});  // table, mat
  x << "<geom name=\"mat\" type=\"box\" size=\"0.3 0.3 0.0005\" pos=\"" << kBagCentreX << " "
    << kBagCentreY << " " << zt - 0.0003
    << "\" material=\"mat\" contype=\"0\" conaffinity=\"0\"/>\n";
  // Camera (MuJoCo cameras look along -z with y up: x_mj = x_C, y_mj = -y_C).
  {
    const Eigen::Isometry3d X_WC = camera_pose_X_WC(cfg.camera);
    const Eigen::Vector3d xm = X_WC.linear().col(0), ym = -X_WC.linear().col(1);
    x << "<camera name=\"rgbd\" pos=\"" << v3(X_WC.translation()) << "\" xyaxes=\"" << v3(xm) << " "
      << v3(ym) << "\" fovy=\"" << camera_fovy_deg(cfg.camera) << "\"/>\n";
  }
}

void write_arm(std::ostringstream& x, const SimConfig& cfg, const clearbag::RobotDescription& robot,
               BodyBits& bodies) {
  using namespace collision_bits;
  // The arm, from the one robot description.
  int depth = 0;
  for (const auto& link : robot.chain) {
    x << "<body name=\"" << link.link_name << "\" pos=\"" << v3(link.origin_xyz) << "\" quat=\""
      << quat_of(clearbag::rotation_from_rpy(link.origin_rpy)) << "\">\n";
    ++depth;
    if (link.revolute) {
      const int jidx = std::stoi(link.joint_name.substr(link.joint_name.size() - 1));
      x << "<joint name=\"" << link.joint_name << "\" type=\"hinge\" axis=\"0 0 1\" range=\""
        << link.lower_rad << " " << link.upper_rad << "\" armature=\"" << kArmArmature[jidx]
        << "\" damping=\"0.5\"/>\n";
    }
    write_inertial(x, link);
    write_collisions(x, link);
    std::vector<GeomBits> link_bits(link.collisions.size(), GeomBits{kArm, kTable});
    if (link.link_name == "right_hand") {
      link_bits.push_back({kArm, kTable});  // the housing
      bodies.push_back({link.link_name, link_bits});
      x << "<inertial pos=\"0 0 0.05\" mass=\"0.5\" diaginertia=\"0.001 0.001 0.001\"/>\n";
      write_gripper(x, robot, cfg, bodies);
    } else if (!link_bits.empty()) {
      bodies.push_back({link.link_name, link_bits});
    }
  }
  for (; depth > 0; --depth) x << "</body>\n";
}

// The ball, the film particles and the mocap handles that crumple the bag.
void write_ball_and_film(std::ostringstream& x, const SimConfig& cfg, const BagLayout& bag,
                         BodyBits& bodies) {
  using namespace collision_bits;
  const auto& bp = cfg.bag_params;
  const double zt = cfg.table_z_m;
  // The ball (meets film, pad faces and the table).
  x << "<body name=\"ball\" pos=\"" << kBagCentreX << " " << kBagCentreY << " "
    << zt + 2 * bp.particle_radius_m + bp.ball_radius_m << "\"><freejoint name=\"ball_free\"/>"
    << "<geom name=\"ball\" type=\"sphere\" size=\"" << bp.ball_radius_m << "\" mass=\""
    << bp.ball_mass_kg << "\" material=\"ball\" contype=\"" << kBall
    << "\" conaffinity=\"0\" friction=\"0.4 0.005 0.0001\" solref=\"0.004 1\" "
       "solimp=\"0.9 0.99 0.001\"/></body>\n";
  bodies.push_back({"ball", {GeomBits{kBall, 0}}});
  // Film particles: 3 slide joints each (they translate; the film's shape is in their positions).
  for (std::size_t k = 0; k < bag.nodes.size(); ++k) {
    const auto& n = bag.nodes[k];
    const int ct = n.layer == FilmLayer::kTop      ? kFilmTop
                   : n.layer == FilmLayer::kBorder ? (kFilmBottom | kSeal)
                                                   : kFilmBottom;
    // The ball meets the particle's own sphere, or (BagParams::ball_contact_radius_m larger) a
    // larger massless sphere that meets nothing else.
    const bool ball_sphere = bp.has_ball_contact_spheres();
    const int ball_bit = ball_sphere ? 0 : kBall;
    const int ca = n.layer == FilmLayer::kTop ? (kFilmBottom | ball_bit) : ball_bit;
    const int tile_ca =
        0;  // the tiles meet only the soles (their contype against the pads' affinity)
    const std::string film = "film_" + std::to_string(k);
    std::vector<GeomBits> film_geoms = {GeomBits{ct, ca}, GeomBits{kTile, tile_ca}};
    if (ball_sphere) film_geoms.push_back(GeomBits{0, kBall});
    bodies.push_back({film, film_geoms});
    x << "<body name=\"" << film << "\" pos=\"" << kBagCentreX + n.x_m << " " << kBagCentreY + n.y_m
      << " " << zt + n.z0_m << "\" childclass=\"film\">"
      << "<joint name=\"film_" << k << "_x\" axis=\"1 0 0\"/><joint name=\"film_" << k
      << "_y\" axis=\"0 1 0\"/><joint name=\"film_" << k << "_z\" axis=\"0 0 1\"/>"
      << "<geom mass=\"" << n.mass_kg << "\" contype=\"" << ct << "\" conaffinity=\"" << ca
      << "\"/>";
    // The tile, then the ball's sphere: geoms of the particle's own body.
    x << "<geom type=\"box\" size=\"" << 0.45 * bag.pitch_x_m << " " << 0.45 * bag.pitch_y_m << " "
      << bp.tile_half_thickness_m << "\" mass=\"0\" contype=\"" << kTile << "\" conaffinity=\""
      << tile_ca << "\"/>";
    if (ball_sphere)
      x << "<geom size=\"" << bp.ball_contact_radius_m
        << "\" mass=\"0\" contype=\"0\" conaffinity=\"" << kBall << "\"/>";
    x << "<site name=\"fs_" << k << "\"/></body>\n";
  }
  // Mocap handles that crumple the bag by displacement (see World::crumple).
  for (int h = 0; h < 2; ++h)
    x << "<body name=\"pusher_" << h << "\" mocap=\"true\" pos=\"0 0 -1\"/>\n";
  x << "</worldbody>\n";
}

void write_film_links(std::ostringstream& x, const BagLayout& bag) {
  // Film edges: inextensible links between neighbours (equalities on spatial tendons), length-
  // limited diagonals against shear, and bending struts along the zip strip.
  struct Link {
    int a, b;
    int kind;
  };  // kind 0 edge, 1 diagonal, 2 zip strut
  std::vector<Link> links;
  auto add = [&](int a, int b, int kind) {
    if (a == b) return;
    for (const auto& l : links)
      if ((l.a == a && l.b == b) || (l.a == b && l.b == a)) return;
    links.push_back({a, b, kind});
  };
  for (FilmLayer layer : {FilmLayer::kBottom, FilmLayer::kTop}) {
    for (int j = 0; j < bag.nodes_y; ++j) {
      for (int i = 0; i < bag.nodes_x; ++i) {
        const int a = bag.index(i, j, layer);
        if (i + 1 < bag.nodes_x) add(a, bag.index(i + 1, j, layer), 0);
        if (j + 1 < bag.nodes_y) add(a, bag.index(i, j + 1, layer), 0);
        if (i + 1 < bag.nodes_x && j + 1 < bag.nodes_y) {
          add(a, bag.index(i + 1, j + 1, layer), 1);
          add(bag.index(i + 1, j, layer), bag.index(i, j + 1, layer), 1);
        }
        if (j == bag.nodes_y - 2 && i + 2 < bag.nodes_x) add(a, bag.index(i + 2, j, layer), 2);
      }
    }
  }
  x << "<tendon>\n";
  for (std::size_t t = 0; t < links.size(); ++t) {
    const auto& l = links[t];
    const auto& na = bag.nodes[l.a];
    const auto& nb = bag.nodes[l.b];
    const double rest = std::sqrt(std::pow(na.x_m - nb.x_m, 2) + std::pow(na.y_m - nb.y_m, 2) +
                                  std::pow(na.z0_m - nb.z0_m, 2));
    x << "<spatial name=\"ft_" << t << "\"";
    if (l.kind == 1) x << " limited=\"true\" range=\"0 " << rest << "\"";
    if (l.kind == 2) x << " limited=\"true\" range=\"" << 0.9 * rest << " " << 1.01 * rest << "\"";
    x << " solreflimit=\"0.004 1\"><site site=\"fs_" << l.a << "\"/><site site=\"fs_" << l.b
      << "\"/></spatial>\n";
  }
  x << "</tendon>\n<equality>\n";
  for (std::size_t t = 0; t < links.size(); ++t)
    if (links[t].kind == 0)
      x << "<tendon tendon1=\"ft_" << t << "\" solref=\"0.004 1\" solimp=\"0.9 0.95 0.001\"/>\n";
  for (int h = 0; h < 2; ++h)
    x << "<connect name=\"grab_" << h << "\" body1=\"pusher_" << h
      << "\" body2=\"film_0\" anchor=\"0 0 0\" active=\"false\" solref=\"0.01 1\"/>\n";
  x << "</equality>\n";
}

// Body pairs whose geoms can never meet by their bits: MuJoCo pairs bodies by bounding boxes first
// and rejects such geom pairs one by one afterwards; excluding them is exact and cheaper. Two
// bodies of one geom each MuJoCo's broad phase pairs only when their bits meet: no need.
void write_exclusions(std::ostringstream& x, const BodyBits& bodies) {
  x << "<contact>\n";
  for (std::size_t a = 0; a < bodies.size(); ++a)
    for (std::size_t b = a + 1; b < bodies.size(); ++b)
      if ((bodies[a].second.size() > 1 || bodies[b].second.size() > 1) &&
          !can_meet(bodies[a].second, bodies[b].second))
        x << "<exclude body1=\"" << bodies[a].first << "\" body2=\"" << bodies[b].first << "\"/>\n";
  x << "</contact>\n";
}

void write_actuators(std::ostringstream& x, const clearbag::RobotDescription& robot) {
  // Contacts between a pad face and the film never exist (bits); film particles that start
  // touching neighbours in the other layer are fine (the layers are 1 cm apart at rest).
  x << "<actuator>\n";
  for (const auto* j : robot.joints())
    x << "<motor name=\"" << j->joint_name << "\" joint=\"" << j->joint_name << "\" ctrlrange=\""
      << -j->effort_limit_nm << " " << j->effort_limit_nm << "\"/>\n";
  x << "<motor name=\"finger_l\" joint=\"finger_l\" ctrlrange=\"-40 40\"/>\n"
       "<motor name=\"finger_r\" joint=\"finger_r\" ctrlrange=\"-40 40\"/>\n";
  x << "</actuator>\n</mujoco>\n";
}

}  // namespace

std::string build_world_mjcf(const SimConfig& cfg, const clearbag::RobotDescription& robot) {
  cfg.validate();
  const BagLayout bag = make_bag_layout(cfg.bag_params);
  std::ostringstream x;
  BodyBits bodies;  // collision bits of every body's geoms, for the exclusions
  x << std::setprecision(10);
  write_header(x, cfg);
  write_scene(x, cfg, bodies);
  write_arm(x, cfg, robot, bodies);
  write_ball_and_film(x, cfg, bag, bodies);
  write_film_links(x, bag);
  write_exclusions(x, bodies);
  write_actuators(x, robot);
  return x.str();
}

}  // namespace clearbag::sim

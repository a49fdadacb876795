#pragma once
/// The MJCF text of the simulated world, generated from the ONE robot description
/// (clearbag::sawyer_description()) plus the gripper, table, ball, bag and camera.
///
/// Names the rest of the module relies on: bodies right_l0..right_l6, right_hand, finger_l,
/// finger_r, ball, film_<k>, pusher_0/1 (mocap); joints right_j0..right_j6, finger_l, finger_r,
/// ball_free, film_<k>_x/y/z; site tool (the point E, at X_HE on right_hand); camera rgbd;
/// equalities grab_0/1 (inactive, used to crumple). The bag is laid out at its nominal pose
/// (centre (0.545, 0.086), yaw 0); seeds move it through qpos, so one model serves every seed.

#include <string>
#include <vector>

#include "clearbag/core/robot_description.hpp"
#include "clearbag/sim/sim_config.hpp"

namespace clearbag::sim {

/// Collision groups (contype/conaffinity bits), chosen so that: film layers do not collide with
/// themselves but with each other; the ball meets film, table and pad faces; pad soles (the
/// fingertip ends) meet the table and the film's tiles (a flat box per particle, as wide as the
/// particle pitch, that meets nothing else: the soles always find the film where there is film,
/// though the spheres that carry the film's other contacts are 2 cm apart); pad faces meet the ball
/// and table, not the film (what film the faces catch is the capture model's job, see world.hpp),
/// except the seal bead (kSeal, on the border particles) when CaptureParams::faces_push_seal: the
/// bead is thicker than the film and a closing face pushes it along.
namespace collision_bits {
inline constexpr int kTable = 1, kFilmTop = 2, kFilmBottom = 4, kBall = 8, kSole = 16, kFace = 32,
                     kArm = 64, kTile = 128, kSeal = 256;
}

/// Which layer a film particle belongs to.
enum class FilmLayer { kBorder, kBottom, kTop };

/// Layout of the bag's particles in the bag frame O (x across, y along, zip strip at +y).
struct BagLayout {
  int nodes_x = 0, nodes_y = 0;
  double pitch_x_m = 0, pitch_y_m = 0;
  struct Node {
    int i = 0, j = 0;  ///< grid index
    FilmLayer layer = FilmLayer::kBorder;
    bool zip = false;         ///< in the stiffer zip strip row
    double x_m = 0, y_m = 0;  ///< rest position in O [m]
    double z0_m = 0;          ///< height above the table in the model's reference layout [m]
    double mass_kg = 0;
  };
  std::vector<Node> nodes;
  /// Particle index at grid (i, j) in a layer (border nodes are shared).
  int index(int i, int j, FilmLayer layer) const;
  /// Border ring in order around the bag (particle indices).
  std::vector<int> border_ring() const;
  std::vector<int> lut_bottom, lut_top;  // nodes_x * nodes_y each
};

BagLayout make_bag_layout(const BagParams& p);

/// The full MJCF document for `config` (the seed is not used: see above).
std::string build_world_mjcf(const SimConfig& config, const clearbag::RobotDescription& robot);

/// Nominal bag centre in W [m] (under the camera's target point).
inline constexpr double kBagCentreX = 0.545, kBagCentreY = 0.086;

/// Gripper geometry in the right_hand frame H (z out of the flange, y the closing direction).
struct GripperGeometry {
  double pad_width_m = 0.020;       ///< along x_H [m]
  double pad_thickness_m = 0.008;   ///< along y_H [m]
  double pad_height_m = 0.020;      ///< along z_H; the pad centre is the tool point E [m]
  double sole_thickness_m = 0.001;  ///< the pad's end cap that touches film and table [m]
  double max_opening_m = 0.042;     ///< stroke [m]
};
inline constexpr GripperGeometry kGripper{};

}  // namespace clearbag::sim

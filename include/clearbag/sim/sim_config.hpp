#pragma once
/// Configuration of the simulated world: bag, gripper tips, capture model, camera, solver, look.
///
/// Every field has a default, a unit and a valid range; SimConfig::validate() throws ConfigError
/// naming the bad field. Frames: W is the robot base frame (z up); the table top is the plane
/// z_W = table_z_m.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "clearbag/sim/film_look.hpp"

namespace clearbag::sim {

/// Fingertip pad material (paper: 'rubber' grips film, 'tape' is slippery).
enum class TipMaterial { kRubber, kTape };
/// Bag state: `flat` (dropped flat and settled) or `crumpled` (compressed into raised creases).
enum class BagState { kFlat, kCrumpled };

TipMaterial parse_tip_material(const std::string& s);  ///< "rubber" | "tape", else ConfigError
BagState parse_bag_state(const std::string& s);        ///< "flat" | "crumpled", else ConfigError
std::string to_string(TipMaterial t);
std::string to_string(BagState b);

/// Contact settings of a fingertip material. See docs/sim.md for the reasons behind the values.
struct TipMaterialParams {
  double friction = 1.8;              ///< sliding friction coefficient against film [-]
  double solref_timeconst_s = 0.004;  ///< contact time constant (softness) [s]
  double solimp_dmin = 0.90;          ///< contact impedance at zero penetration [-]
};
/// rubber: mu 1.8, soft (impedance 0.90); tape: mu 0.35, harder (0.95). Both 4 ms: at 2 ms the
/// 25 mg film particles squeezed under a pad blew up.
TipMaterialParams tip_material_params(TipMaterial t);

/// The bag: two film layers of particles joined at a shared border ring (the seal).
struct BagParams {
  /// Film size [m]: the recorded bag's 25 x 27 cm. The real frames show this bag (it covers 80 %
  /// of the data crop, more film than a whole 18 x 20 cm bag has: docs/sim.md, "Bag size"), and
  /// only at the recorded size do the simulated frames match the real ones (whole-frame colour and
  /// edge statistics) and does the paper's classical planner stop choosing the bag's outline.
  /// `--bag-size-cm 18x20 --bag-nodes 10x11` on every `clearbag sim` command builds an 18 x 20 cm
  /// bag.
  double size_x_m = 0.25;  ///< film width along the bag's x axis [m]
  double size_y_m = 0.27;  ///< film length along the bag's y axis (zip strip at +y) [m]
  /// Particles per layer along x and y (border included), >= 4: 2.3 cm pitch. Keep the pitch near
  /// 2 cm for another size: at 25 x 27 cm, 10 x 11 (2.8 cm) let the ball squeeze out between four
  /// particles of a lifted bag; 12 x 13 (2.3 cm) held it (18 x 20 cm: 10 x 11, 2 cm).
  int nodes_x = 12;
  int nodes_y = 13;                   ///< particles along y per layer, >= 4
  double particle_radius_m = 0.0015;  ///< collision radius of a film particle [m]
  /// Radius of the film's particles as the ball meets them [m], >= particle_radius_m. Larger: a
  /// second, massless sphere per particle that only the ball meets (the film between particles
  /// has no collision geometry; a larger sphere narrows the holes of the particle grid that the
  /// 20 mm ball could pass). Equal: the particle's own sphere, no extra geom. 4 mm: with 1.5 mm,
  /// the ball left the lifted 25 x 27 cm bag (2.3 cm pitch) in 3 of 49 calibration pinches and 2
  /// of 120 trials (docs/sim.md, "The recorded bag as the default").
  double ball_contact_radius_m = 0.004;
  /// Whether the ball meets a particle's own massless ball-contact sphere (`ballcontact_k`)
  /// rather than the particle's collision sphere: the one test the MJCF builder and the World use.
  bool has_ball_contact_spheres() const { return ball_contact_radius_m > particle_radius_m; }
  /// Film mass, both layers and zip [kg]: 12.5 mg/cm^2 of bag area, 6.25 per layer (8.4 g at
  /// 25 x 27 cm, 4.5 g at 18 x 20 cm).
  double mass_kg = 0.0045 * (0.25 * 0.27) / (0.18 * 0.20);
  double zip_mass_fraction = 0.2;  ///< share of the mass in the zip strip row [-]
  /// The top layer's links are this much longer than those of a tent drawn over the ball (a
  /// little loose film for wrinkles) [-].
  double top_slack = 0.02;
  double film_friction = 0.5;  ///< film-film and film-table friction [-]
  /// Viscous damping of each film particle's three slide joints against the world [N s/m], in
  /// (0, 0.01]: a drag F = -c v on every particle, the same in every phase (settling, descent,
  /// closing, lift, hold). It stands for the air's drag and the film's internal losses and keeps
  /// the particle grid from ringing. Chosen by the pinch calibration: docs/design/film_damping.md.
  double film_damping_n_s_m = 0.0005;
  /// Half-thickness of a particle's tile (the flat box that the pad soles meet), centred on the
  /// particle [m], in (0, particle_radius]. The top layer's particles do not meet the tiles: they
  /// meet only the bottom's spheres, so the layers lie interpenetrated and pads at grasp height
  /// barely press flat film; the soles still touch lying film, which the drag fold needs.
  double tile_half_thickness_m = 0.0015;
  double ball_radius_m = 0.020;       ///< ping-pong ball [m]
  double ball_mass_kg = 0.0027;       ///< [kg]
  double max_center_offset_m = 0.03;  ///< bag centre randomised within +- this of the nominal [m]
  /// Mean offset of the bag centre along x_W from the nominal (the point under the image centre)
  /// [m]: in the recordings the bag's columns centre 2.5 px (1.1 cm) and the ball 5 px (2.3 cm)
  /// left of the image centre at 64x36 (docs/sim.md, "Realism").
  double mean_center_dx_m = -0.012;
  /// The yaw puts the zip strip along image y (the bag's x axis along y_W), at the image's left or
  /// right with equal odds, as in the recordings (91 % of their strips in the outer quarters,
  /// most long ones within 15-30 deg of vertical); the yaw about that is normal with this
  /// deviation [rad], in [0, pi].
  double zip_yaw_sd_rad = 0.44;
  double ball_offset_fraction =
      0.35;                         ///< ball placed within +- this fraction of the half sizes [-]
  int crumple_pushes = 2;           ///< compressions applied to make a crumpled state, >= 1
  double crumple_ratio_min = 0.25;  ///< each compression shortens the bag by this fraction ... [-]
  double crumple_ratio_max = 0.40;  ///< ... up to this fraction [-]
};

/// The modelled part of grasping: which film the closing fingertips catch and how it slips.
struct CaptureParams {
  double h_min_m = 0.004;        ///< film counts as caught when it stands this high above the table
                                 ///< between the pad faces at closure [m]
  double capture_gap_m = 0.006;  ///< finger gap at which the catch is decided [m]
  double seal_bead_height_m = 0.003;  ///< the sealed border is a bead this thick: caught whenever
                                      ///< it lies between the faces [m]
  /// The pad faces collide with the seal bead (the border particles), so a closing face pushes the
  /// bead toward the other face, as a real face pushes the thicker sealed border; faces never
  /// collide with the rest of the film (see world.hpp). Off: the bead is caught only where the
  /// film's own motion leaves it between the faces.
  bool faces_push_seal = true;
  double anchor_stiffness_n_m = 8.0;    ///< spring from a caught particle to its pad point [N/m]
  double anchor_damping_n_s_m = 0.004;  ///< [N s/m]
  double grip_force_n = 10.0;           ///< default squeeze of the gripper [N]
  /// Share of the squeeze that a thin fold of film carries between hard tape pads (they bear on
  /// each other around it; a soft rubber pad conforms and the fold carries all of it, 1) [-].
  /// Chosen by scripted pinches of tape across a crease on the recorded bag's 20 seeds (the
  /// paper: tape on crumpled bags held 3 of 9, 2 of the failures slipping while lifting): a cap
  /// of about 0.12 N against the 0.109 N of bag and ball. The trial fit
  /// (docs/design/trial_fit.md) finds 0.0175 and 0.0225 equally consistent with the paper's
  /// trial counts (classical planner, 6 seeds a cell).
  double tape_fold_force_share = 0.0175;
  /// Share of the squeeze that the seal bead carries between hard tape pads (rubber: 1) [-]. On
  /// the paper's flat bags the classical planner with tape chose good grasps such as the edge
  /// about as often as with rubber (3 of 5) and none of the 5 trials held: between hard pads the
  /// bead carries what a fold carries. Scripted pinches of tape on a flat bag's seal (20 seeds):
  /// 0.0175 holds 1 of 20 (the rest slip while lifting), 0.05 holds 10 of 10
  /// (docs/design/seal_share.md).
  double tape_seal_force_share = 0.0175;
  /// Drag fold (modelled: the film's 2 cm particles cannot buckle between faces 6 mm apart). A
  /// sole that presses film while it closes drags that film along when its friction exceeds the
  /// film's on the film or table below (rubber 1.8 > 0.5; tape 0.35 < 0.5 slides over it). Film
  /// dragged from both sides toward each other by D_l + D_r has that much excess length between
  /// the faces, which folds up as a doubled sheet (D_l + D_r) / 2 high; a fold of at least h_min
  /// is caught: the particles the soles pressed last are held like caught film.
  bool drag_fold = true;
};

/// One face's Coulomb limit on the film it holds [N]: the tips' friction x the squeeze
/// `grip_force_n` x the share of the squeeze that the caught film carries (1 between rubber pads;
/// between tape pads `tape_seal_force_share` for the seal bead, `tape_fold_force_share` for other
/// film). The anchors of one catch split two faces' limits between them.
double anchor_force_cap_n(const CaptureParams& cp, TipMaterial tips, bool bead,
                          double grip_force_n);

/// The RGB-D camera (RealSense-like), looking down at the table point under the image centre.
struct CameraParams {
  int width_px = 1280, height_px = 720;
  double px_per_m_at_target = 2200.0;  ///< scale at the target point (paper: 22 px/cm) [px/m]
  Eigen::Vector3d p_W_target{0.545, 0.086, -0.015};  ///< point under the image centre [m]
  double distance_m = 0.45;                          ///< eye to target [m]
  double tilt_rad = 0.5236;  ///< camera axis from vertical, leaning toward +y_W (image top) [rad]
  double znear_m = 0.05, zfar_m = 3.0;  ///< clipping [m]
};

struct SimConfig {
  BagState bag = BagState::kCrumpled;
  TipMaterial tips = TipMaterial::kTape;
  std::uint64_t seed = 0;
  double timestep_s = 0.001;   ///< physics step [s], (0, 0.005]
  int solver_iterations = 40;  ///< CG iterations, >= 5
  /// CG stops early when its scaled cost improvement or gradient falls below this, in (0, 1e-3]
  /// (MuJoCo's default 1e-8). Used while the episode runs; World::prepare settles a bag state
  /// always at 1e-8, so the settled (cached) states do not depend on it.
  double solver_tolerance = 1e-8;
  /// The episode's physics step [s] (after World::prepare; 0 = timestep_s). Settled (cached) states
  /// are always made at timestep_s, so they do not depend on it. A value that divides the 5 ms
  /// control cycle keeps the controller at 200 Hz (1.25 ms: 4 steps, 5/3 ms: 3, 2.5 ms: 2). MuJoCo
  /// stiffens no contact below 2 steps: a 4 ms contact time constant acts as 5 ms at 2.5 ms.
  /// At 5/3 ms the calibration's tape pinches on the ball and on creases go unstable as the pads
  /// land.
  double episode_timestep_s = 0.00125;
  /// Table top height in W [m]: the robot cell's (control::RobotCell::table_z_m, which the trials
  /// and the ROS sim node set here; the world itself knows no controller). At the cell's grasp
  /// height (E at z_W = -0.015) the pad ends are 3 mm above the table (they press a lying double
  /// layer of film, and touch the seal bead).
  double table_z_m = -0.028;
  /// A runaway: a body DoF faster than max_speed_m_s [m/s, rad/s for hinges; the ball's spin 20x]
  /// on max_speed_steps steps in a row, or faster than twice it at once, or not finite. A contact's
  /// kick passes 5 m/s for one step and decays (docs/sim.md, "Stability"); 1 = any step over it.
  double max_speed_m_s = 5.0;
  int max_speed_steps = 3;
  BagParams bag_params;
  CaptureParams capture;
  CameraParams camera;
  /// How the renderer draws the film, mat, ball and camera noise (appearance only: the physics
  /// never reads it, and the settled states do not depend on it).
  FilmLook look;
  /// Throws ConfigError naming the first bad field.
  void validate() const;
};

}  // namespace clearbag::sim

#pragma once
/// The simulated world: the Sawyer with its gripper, the table, the ball and the bag in MuJoCo.
///
/// One World owns one mjModel and one mjData (a worker's private copy: the model is edited at run
/// time only where MuJoCo 2.2.2 keeps switches in it: equality activation and the ball's radius
/// while it is inserted). Build it from a SimConfig, call prepare() to make the seed's settled bag
/// state (cached on disk if asked), then command the arm and gripper and step. The robot side
/// reaches the physics only through those commands (joint velocities, gripper opening and force),
/// as a real arm's actuators do: nothing in the world knows what the controller plans.
///
/// The World's source is split by job: world.cpp (model, commands, stepping, stability),
/// capture_model.cpp, bag_setup.cpp (making and caching the settled bag state), ground_truth.cpp,
/// sim_state.cpp (save/restore, binary files), step_profile.cpp, model_cache.cpp.
///
/// Stability: after every step the world checks MuJoCo's warnings (d->warning), NaN/Inf and
/// runaway speeds; on any of them it is `unstable` for good (status() says why, with the seed)
/// and step() returns false.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "clearbag/core/camera_model.hpp"
#include "clearbag/core/robot.hpp"
#include "clearbag/core/robot_description.hpp"
#include "clearbag/sim/capture_state.hpp"
#include "clearbag/sim/ground_truth.hpp"
#include "clearbag/sim/mjcf_builder.hpp"
#include "clearbag/sim/sim_config.hpp"
#include "clearbag/sim/sim_state.hpp"
#include "clearbag/sim/step_stats.hpp"

namespace clearbag::sim {

/// Episode status.
struct WorldStatus {
  bool unstable = false;
  std::string reason;  ///< e.g. "seed 12: MuJoCo warning BADQACC at t=0.532 s"
  /// The fastest DoF since the episode began (the end of prepare(), or restore_state()), the ball's
  /// spin left out: how close a run came to SimConfig::max_speed_m_s [m/s, rad/s for the arm's
  /// hinges], and which DoF.
  double peak_speed = 0;
  int peak_speed_dof = -1;
  int fast_steps = 0;  ///< steps in a row so far with a DoF over the cap (check_stability)
};

class World {
 public:
  /// Builds the model from `config` and the Sawyer description; the arm starts at q_neutral with
  /// the gripper open, the bag at its unplaced reference layout. Throws ConfigError /
  /// runtime_error.
  explicit World(const SimConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const SimConfig& config() const { return config_; }
  const clearbag::RobotDescription& robot() const { return robot_; }
  const BagLayout& bag_layout() const { return bag_; }
  const mjModel* model() const { return m_; }
  mjModel* mutable_model() { return m_; }
  mjData* data() { return d_; }
  const mjData* data() const { return d_; }
  /// A scratch mjData of this world's model (kinematics on the side, e.g. solve_ik), as fresh as
  /// mj_makeData's (mj_resetData on a spare of the process's pool; making one costs ~1.5 s for
  /// this model's ~250 MB buffer); back to the pool when released. Thread-safe.
  using ScratchData = std::unique_ptr<mjData, std::function<void(mjData*)>>;
  ScratchData scratch_data() const;

  /// Makes the seed's bag state: random pose, yaw and ball position, ball inserted, crumpled if
  /// the config asks, settled. With a cache_dir, a state settled before is loaded instead (and a
  /// new one saved). Returns false when the bag went unstable while being made.
  bool prepare(const std::string& cache_dir = "");
  /// Wall seconds the last prepare() spent simulating (0 when loaded from the cache).
  double last_prepare_wall_s() const { return prepare_wall_s_; }

  /// Places the arm at q [rad] with zero velocity (for scripted starts).
  void set_arm_configuration(const JointVector& q_rad);
  /// Joint velocity command [rad/s], held until the next command; clamped to the limits, zeroed
  /// where it would push past a position limit, NaN treated as 0.
  void command_joint_velocity(const JointVector& qdot_rad_s);
  /// Gripper command: both fingers move (at 0.1 m/s of opening) toward the opening, pushing with
  /// at most max_force_n.
  void command_gripper(const GripperCommand& command);

  /// Advances n physics steps. Returns false (and stops stepping) once unstable.
  bool step(int n = 1);
  double time_s() const { return d_->time; }
  double timestep_s() const { return m_->opt.timestep; }
  const WorldStatus& status() const { return status_; }

  // ground truth
  JointState joint_state() const;
  Eigen::Isometry3d X_WE() const;  ///< tool site pose
  Eigen::Isometry3d X_WH() const;  ///< right_hand flange pose
  double gripper_opening_m() const;
  Eigen::Vector3d ball_position_W() const;
  Eigen::Vector3d film_position_W(int particle) const;
  std::vector<Eigen::Vector3d> film_positions_W() const;
  /// Bag frame O: centre of the border ring, yaw of its x axis, on the table [m, rad].
  Eigen::Isometry3d X_WO() const;
  /// Heights above the table of all film particles; `lift_height_m` sets fraction_above_lift.
  FilmHeightStats film_heights(double lift_height_m = 0.10) const;
  /// What lies under the world point p_W (its z is ignored): ball, edge (within 12 mm of the
  /// seal), crease (film within 12 mm raised >= 8 mm above the lying film), flat, or off the bag.
  SpotLabel classify_point(const Eigen::Vector3d& p_W) const;
  /// Whether film lies under the world point p_W (its z is ignored): inside the table-plane
  /// projection of a triangle of either film layer. Unlike the border polygon this holds where
  /// the seal is folded over the bag (the polygon then crosses itself).
  bool on_bag(const Eigen::Vector3d& p_W) const;
  /// The highest raised film point that is not near the ball or the seal, and the direction
  /// along the ridge there (unit, in the table plane); nullopt on a flat bag.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> highest_crease() const;
  /// Whether the ball sits between the two layers (inside the border ring in the table plane and
  /// below the top layer above it).
  bool ball_inside_bag() const;
  /// Ball held between the pad faces (both faces touch it).
  bool ball_between_pads() const;

  const CaptureState& capture() const { return capture_; }

  /// Profiling: counts contacts, constraint rows and solver iterations per step and turns on
  /// MuJoCo's timers (process-wide mjcb_time, cleared when no World profiles any more) while on.
  /// Stepping is unchanged, bit for bit.
  void set_step_profiling(bool on);
  /// The counters since the last call (or since profiling was turned on); resets them.
  StepStats take_step_stats();
  /// Called after every physics step (diagnostics and tests, e.g. to look at d->contact); empty
  /// by default. It must not change the world. It runs inside the step: a MuJoCo error it raises
  /// (MujocoError) ends the episode like one in mj_step (status() unstable, with the message).
  void set_step_observer(std::function<void()> fn) { step_observer_ = std::move(fn); }

  SimState save_state() const;
  /// Puts the world back to `s` (bit for bit: it then steps exactly as the saved world did).
  void restore_state(const SimState& s);

  /// The camera model of the simulated RGB-D camera (pinhole at X_WC, grasp plane at the paper's
  /// grasp height -0.015 m).
  std::shared_ptr<const CameraModel> camera_model() const;

 private:
  /// The episode's step and CG tolerance (SimConfig::episode_timestep_s, solver_tolerance);
  /// prepare() settles with the MJCF's and then switches to these.
  void use_episode_numerics();
  void apply_controls();
  void update_capture();
  void decide_capture();
  void accumulate_drag();
  bool check_stability();
  void set_unstable(std::string reason);  ///< unstable for good, the peak speed kept
  template <bool kProfile>
  bool step_n(int n);  ///< step()'s loop, with or without the step profile
  void place_bag(std::mt19937_64& rng);
  void insert_ball();
  void crumple(std::mt19937_64& rng);
  bool settle(double max_s, double speed_tol_m_s);
  void set_particle_W(int k, const Eigen::Vector3d& p_W);
  std::string cache_key() const;

  SimConfig config_;
  clearbag::RobotDescription robot_;
  BagLayout bag_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::size_t data_key_ = 0;  ///< the MJCF's hash: which spares of the data pool fit this model
  // ids
  int arm_qpos_[kArmDof]{}, arm_dof_[kArmDof]{}, arm_act_[kArmDof]{};
  int finger_qpos_[2]{}, finger_dof_[2]{}, finger_act_[2]{}, finger_body_[2]{};
  int pad_geom_[2]{}, sole_geom_[2]{};
  int tool_site_ = -1, hand_body_ = -1, ball_body_ = -1, ball_geom_ = -1, ball_qpos_ = -1,
      ball_dof_ = -1;
  std::vector<int> film_body_, film_qpos_, film_dof_;
  std::vector<int> film_of_body_;  ///< body id -> film particle index, -1 for other bodies
  int grab_eq_[2]{}, pusher_mocap_[2]{};
  Eigen::Vector2d ball_O_ =
      Eigen::Vector2d::Zero();  // ball position in the bag frame at placement [m]
  // commands
  JointVector qdot_cmd_ = JointVector::Zero();
  double gripper_cmd_m_ = 0.042, gripper_target_m_ = 0.042, gripper_force_n_ = 10.0;
  bool closing_ = false;
  CaptureState capture_;
  WorldStatus status_;
  double prepare_wall_s_ = 0;
  bool profiling_ = false;
  StepStats stats_;
  std::function<void()> step_observer_;
};

}  // namespace clearbag::sim

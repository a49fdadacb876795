#pragma once
/// Slow, supervised tool moves for bring-up: the hover check (the fingertips go to a height
/// above the table point a pixel shows, so a calibration can be seen to be right before anything
/// touches the bag) and the calibration pose list. Each move is the grasp executor's path: a cubic
/// + SO(3) PoseTrajectory from the measured tool pose, tracked by the PD controller, on any Robot
/// (the kinematic robot, the MuJoCo arm, the Sawyer through ROS), at a fraction of the joint speed
/// limits.

#include <optional>
#include <string>

#include "clearbag/control/pd_controller.hpp"
#include "clearbag/control/trajectory.hpp"
#include "clearbag/core/camera_model.hpp"
#include "clearbag/core/robot.hpp"

namespace clearbag::calib {

struct ToolMoveOptions {
  double velocity_scale = 0.3;           ///< share of the Sawyer joint speed limits allowed, (0, 1]
  double max_linear_speed_m_s = 0.05;    ///< the move lasts long enough to keep below this [m/s]
  double max_angular_speed_rad_s = 0.2;  ///< ... and this [rad/s]
  double min_duration_s = 2.0;           ///< [s]
  double settle_s = 3.0;                 ///< time after the trajectory to converge [s]
  double position_tolerance_m = 1e-3;    ///< "reached" [m]
  double angle_tolerance_rad = 0.01;     ///< "reached" [rad]
  control::ControllerConfig controller;  ///< gains and the floor; velocity limits scaled as above
  void validate() const;                 ///< throws ConfigError naming the field
};

struct ToolMoveResult {
  bool reached = false;
  std::string failure;                                           ///< why not, when !reached
  Eigen::Isometry3d X_WE_final = Eigen::Isometry3d::Identity();  ///< measured at the end
  double duration_s = 0.0;             ///< planned trajectory duration [s]
  double max_joint_speed_ratio = 0.0;  ///< max |qdot_i| / Sawyer limit_i commanded [-]
  int cycles = 0;
};

/// One tool move, cycle by cycle: move_tool_to runs it to its end on a Robot; a behaviour of the
/// control node steps it from its own command loop (ros/hover_behaviour.hpp).
class ToolMove {
 public:
  enum class Status { kMoving, kReached, kFailed };
  /// period_s: the robot's control period [s]. Throws ConfigError for bad options.
  ToolMove(const control::ArmModel& model, const Eigen::Isometry3d& X_WE_goal,
           const ToolMoveOptions& options, double period_s);
  /// The command for the measured state; the first call plans the trajectory from it (and fails
  /// a goal that is not finite or below the floor). Zero once the move has ended.
  JointVector step(const JointState& state);
  Status status() const { return status_; }
  /// The result so far (X_WE_final: the tool pose of the last state stepped).
  const ToolMoveResult& result() const { return result_; }
  /// Ends the move as failed (the robot stopped taking commands).
  void fail(const std::string& why);

 private:
  control::ArmModel model_;
  Eigen::Isometry3d X_WE_goal_;
  ToolMoveOptions options_;
  control::PdController controller_;
  std::optional<control::PoseTrajectory> trajectory_;
  double t0_s_ = 0.0;
  Status status_ = Status::kMoving;
  ToolMoveResult result_;
};

/// Moves the tool point E to X_WE_goal on `robot`, then commands zero. Stops (reached = false)
/// when the robot stops taking commands or the goal is not reached within duration + settle_s.
ToolMoveResult move_tool_to(Robot& robot, const control::ArmModel& model,
                            const Eigen::Isometry3d& X_WE_goal,
                            const ToolMoveOptions& options = {});

/// The hover pose for pixel uv: the tool point height_m above the point where the pixel's ray meets
/// the table plane z_W = table_z_m, pointing down (the grasp orientation of yaw 0 nearest
/// R_WE_now). nullopt when the ray misses the plane.
std::optional<Eigen::Isometry3d> hover_pose(const CameraModel& camera, const Eigen::Vector2d& uv_px,
                                            double table_z_m, double height_m,
                                            const Eigen::Matrix3d& R_WE_now);

}  // namespace clearbag::calib

#pragma once
/// Settings of the ROS nodes: one struct per node, each with validate() naming the bad field, and
/// one loader that reads them from the ROS parameter server (the node's private namespace, filled
/// from config/ros.yaml by the launch files). Every field has its default here and in that file.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/executor.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/core/camera_model.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"
#include "clearbag/ros/calibration_views.hpp"
#include "clearbag/ros/command_guard.hpp"
#include "clearbag/ros/hover_behaviour.hpp"
#include "clearbag/ros/intera_gripper.hpp"

namespace ros {
class NodeHandle;
}

namespace clearbag::ros {

/// The RealSense (or simulated camera) topics and the frame-dropping rules.
struct RosCameraConfig {
  std::string color_topic = "/camera/color/image_raw";  ///< bgr8 (rgb8 accepted)
  /// 16UC1 mm, registered to colour: realsense2_camera's with align_depth:=true. Its unaligned
  /// /camera/depth/image_rect_raw is refused with the pinhole model (frame id or size differ).
  std::string depth_topic = "/camera/aligned_depth_to_color/image_raw";
  std::string info_topic = "/camera/color/camera_info";  ///< optional: used when it arrives
  bool use_depth = true;     ///< synchronise colour with depth; false = colour only
  double max_skew_s = 0.02;  ///< colour and depth stamps further apart are not a pair [s] (> 0)
  double max_frame_age_s =
      0.25;  ///< a pair older than this when taken (since it arrived) is dropped [s] (> 0)
  int queue_size = 5;  ///< subscriber and synchroniser queue length [messages] (>= 1)
  /// Pairing of colour and depth: "approximate" (message_filters ApproximateTime within
  /// max_skew_s; may hold a pair until the next message arrives) or "exact" (ExactTime: equal
  /// stamps, a pair as soon as both halves are in: RealSense align_depth, the sim node).
  std::string sync = "approximate";
  /// Not a parameter: set by the vision node's loader in lock-step (with an info_topic). A pair is
  /// never delivered before the first camera_info has arrived: it waits (and is counted in
  /// RosCameraStats::waited_for_info). camera_info comes on its own connection, so under load the
  /// first colour+depth pair can arrive before it; a pinhole camera model without intrinsics gives
  /// no pose, and that frame's proposal would never reach the de-noiser (docs/ros.md, "Lock-step").
  bool wait_for_info = false;

  void validate() const;  ///< throws ConfigError naming the field
};

/// Maps pixels to the base frame W (docs/calibration.md).
///
/// model "paper": the scale-shift mapping px_per_m / centre_px / p_W_centre measured on frames of
/// reference_width_px x reference_height_px (the defaults are the paper's preset: 22 px/cm,
/// centre (640, 360), c = (0.545, 0.086, -0.015) m at 1280x720), scaled to the camera's image
/// size (ScaleShiftCameraModel::resized); "pinhole": camera_info intrinsics and distortion with the
/// camera pose X_WC from pose_source; "none": proposals carry pixels only.
///
/// pose_source (pinhole): "look_at" (camera_eye_W looking at camera_target_W, image u along +x_W),
/// "X_WC" (p_WC and rpy_WC: any rotation), "file" (the JSON that `clearbag calibrate hand-eye`
/// writes, pose_file) or "tf" (a TF lookup from the vision node's base_frame to the colour image's
/// frame_id, e.g. base -> camera_color_optical_frame, published by a static transform).
struct CameraModelConfig {
  std::string model = "paper";
  double px_per_m =
      ScaleShiftCameraModel::paper_full_frame().px_per_m();  ///< paper: scale at the table [px/m]
  Eigen::Vector2d centre_px =
      ScaleShiftCameraModel::paper_full_frame().centre_px();  ///< paper: (u0, v0) [px]
  Eigen::Vector3d p_W_centre =
      ScaleShiftCameraModel::paper_full_frame().p_W_centre();  ///< paper: point under centre_px [m]
  int reference_width_px = 1280,
      reference_height_px = 720;  ///< paper: the frames those were measured on [px]
  std::string pose_source = "look_at";
  Eigen::Vector3d camera_eye_W{0.545, 0.086, 0.60};  ///< look_at: camera centre in W [m]
  Eigen::Vector3d camera_target_W{0.545, 0.086,
                                  -0.015};   ///< look_at: point on the optical axis in W [m]
  Eigen::Vector3d p_WC{0.545, 0.086, 0.60};  ///< X_WC: camera centre in W [m]
  /// X_WC: R_WC as fixed-axis roll, pitch, yaw [rad] (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll));
  /// (pi, 0, 0) looks straight down with image u along +x_W.
  Eigen::Vector3d rpy_WC{M_PI, 0.0, 0.0};
  std::string pose_file;  ///< file: JSON camera pose (clearbag calibrate hand-eye --output)
  /// tf: the frame X_WC is looked up in. Not a parameter: the vision node's base_frame.
  std::string base_frame = "base";
  /// Height of the grasp plane in W [m] (both models): pixels without depth map onto it (pinhole),
  /// and p_W_centre's height (paper). The vision node's loader sets both from the robot cell
  /// (RobotCell::grasp_z_m) unless the parameters camera_model/grasp_z_m or p_W_centre are given.
  double grasp_z_m = -0.015;

  void validate() const;
  /// The scale-shift model of model "paper" for a width_px x height_px image.
  ScaleShiftCameraModel scale_shift(int width_px, int height_px) const;
  /// X_WC from look_at, X_WC or file (the file is read here: ConfigError naming it when it cannot
  /// be read); nullopt for pose_source "tf", which only the camera's node can resolve.
  std::optional<Eigen::Isometry3d> configured_X_WC() const;
  /// The model for a frame with these intrinsics (needed for "pinhole") and the camera pose X_WC
  /// (needed for "pinhole"; configured_X_WC() when not given); nullptr for "none", or when
  /// "pinhole" has no intrinsics or no pose yet.
  std::shared_ptr<const CameraModel> make(const PinholeIntrinsics* K, int width_px, int height_px,
                                          const std::optional<Eigen::Isometry3d>& X_WC = {}) const;
};

/// clearbag_vision_node.
struct VisionNodeConfig {
  std::string planner = "classical";  ///< planner name, as `clearbag detect --planner`
  std::string planner_config;  ///< JSON config of the planner, as `clearbag detect --config` ("" =
                               ///< defaults)
  std::string planner_model;   ///< model file of the learned planner, as `clearbag detect --model`
                               ///< ("" = default)
  double rate_hz = 10.0;       ///< planning and publishing rate [Hz] (> 0)
  std::string base_frame = "base";  ///< frame_id of the proposals (the robot base W)
  std::string proposals_topic = "/clearbag/proposals";
  std::string overlay_topic = "/clearbag/overlay";  ///< debug image (bgr8)
  /// rviz: visualization_msgs/MarkerArray of the proposals (markers.hpp), sent while subscribed.
  std::string markers_topic = "/clearbag/markers/proposals";
  bool publish_overlay = true;
  int max_proposals = 5;  ///< proposals kept per frame (>= 1)
  RosCameraConfig camera;
  CameraModelConfig camera_model;
  /// Simulation only (docs/ros.md, "Lock-step"): plan every frame, in order, as soon as it
  /// arrives (no rate_hz pacing, no stale drop, camera.sync forced to "exact"); each frame's
  /// stamp is taken at full precision from lockstep_frame_time_topic (std_msgs/Float64 from the
  /// sim node) and goes out in the proposals' frame_stamp_s.
  bool lockstep = false;
  std::string lockstep_frame_time_topic = "/clearbag/lockstep/frame_time";

  void validate() const;
};

/// The Sawyer topics and the command loop.
struct RosRobotConfig {
  std::string joint_state_topic = "/robot/joint_states";
  std::string command_topic = "/robot/limb/right/joint_command";
  std::string gripper_command_topic = "/clearbag/gripper/command";
  std::string gripper_state_topic = "/clearbag/gripper/state";
  /// Gripper interface: "clearbag" (clearbag_msgs/GripperCommand and GripperState on the two
  /// topics above: the sim node, or a bridge of your own) or "intera" (Sawyer's electric gripper
  /// through Intera's IO topics, intera_gripper/*; topic names unverified on hardware).
  std::string gripper = "clearbag";
  InteraGripperConfig intera_gripper;  ///< parameters robot/intera_gripper/<field>
  double rate_hz =
      100.0;  ///< JointCommand rate [Hz], >= 100 (Sawyer stops the arm after a 0.2 s gap)
  /// SCHED_FIFO priority of the command thread (1..99; 0 = normal scheduling), with the process's
  /// memory locked (mlockall). When the system refuses either (no CAP_SYS_NICE / rtprio or
  /// memlock limit, docs/robot.md) the node warns and runs without it.
  int realtime_priority = 10;
  /// The robot's command timeout [s], published (latched std_msgs/Float64) on
  /// command_timeout_topic at start, as intera_interface's Limb.set_command_timeout does: with no
  /// command for this long the robot leaves velocity mode. In (0, 1].
  double joint_command_timeout_s = 0.2;
  std::string command_timeout_topic = "/robot/limb/right/joint_command_timeout";
  /// Dry run: every output to the robot (joint commands, the command timeout, gripper commands)
  /// goes under dry_run_prefix instead (<prefix>/joint_command, <prefix>/joint_command_timeout,
  /// <prefix>/gripper_command): the arm does not move; record them with rosbag.
  bool dry_run = false;
  std::string dry_run_prefix = "/clearbag/dry_run";
  CommandGuardConfig guard;
  /// Simulation only, needs /use_sim_time (docs/ros.md, "Lock-step"): one command cycle per joint
  /// state of the sim node (by stamp), computed from that state and published at once with its
  /// stamp, followed by a clearbag_msgs/LockstepCycle on lockstep_cycle_topic; no command thread.
  bool lockstep = false;
  std::string lockstep_cycle_topic = "/clearbag/lockstep/cycle";

  void validate() const;
};

/// clearbag_control_node.
struct ControlNodeConfig {
  std::string proposals_topic = "/clearbag/proposals";
  std::string start_topic = "/clearbag/start";  ///< std_msgs/Empty: begin moving
  std::string stop_topic = "/clearbag/stop";    ///< std_msgs/Empty: safe stop (latched)
  std::string status_topic = "/clearbag/control_status";
  /// rviz: MarkerArray of the de-noiser's clusters, its decision and the cell (markers.hpp), at
  /// 10 Hz while subscribed.
  std::string markers_topic = "/clearbag/markers/control";
  /// With robot.lockstep: the stamp of every proposals message, echoed (std_msgs/Header) once
  /// it is in the node's inbox, so the sim node can hold its clock until then.
  std::string proposals_ack_topic = "/clearbag/lockstep/proposals_received";
  double max_proposal_age_s =
      0.5;  ///< proposals older than this (since arrival) are ignored [s] (> 0)
  /// "grasp" (de-noiser + grasp executor of module control), "home" (move to q_neutral and hold)
  /// "calibration_views" (the hand-eye views through the pose list: calibration_views.hpp) or
  /// "hover" (the fingertips above a table point: hover_behaviour.hpp).
  std::string behaviour = "grasp";
  double home_gain_1_s = 1.0;  ///< joint-space gain of the move to q_neutral [1/s] (> 0)
  /// Grasp behaviour: perception ends this long after the first frame [s] (a forced decision),
  /// and the execution may take this long [s] (PipelineConfig::max_perceive_s, max_execute_s).
  double max_perceive_s = 10.05;
  double max_execute_s = 90.0;
  /// Homing's share of each joint's velocity limit, (0, 1] (Intera's move_to_neutral: 0.3).
  double home_speed_ratio = 0.3;
  /// intera_core_msgs/RobotAssemblyState: E-stop, error or disable latches a stop.
  std::string robot_state_topic = "/robot/state";
  /// intera_core_msgs/CollisionDetectionState: a collision latches a stop ("" = not watched).
  std::string collision_topic = "/robot/limb/right/collision_detection_state";
  /// A start needs a /robot/state saying enabled and clear; false only for stand-ins without it.
  bool require_robot_state = true;
  bool exit_when_stopped = true;  ///< leave the node once the safe stop has been held
  /// The robot cell (tool length, table, grasp plane, floor, lift, workspace box): parameters
  /// cell/preset (clearbag | paper), cell/file (a JSON cell file) and cell/<field>, over the
  /// shared /clearbag_cell namespace (load_robot_cell). Applied to `executor` before its own
  /// parameters.
  control::RobotCell cell;
  RosRobotConfig robot;
  control::DenoiserConfig denoiser;  ///< parameters denoiser/<field>, the struct's field names
  control::ExecutorConfig executor;  ///< parameters executor/<field>, the struct's field names
  pipeline::ReachabilityConfig reachability;  ///< parameters reachability/<field>
  CalibrationViewsConfig calibration_views;   ///< parameters calibration_views/<field>
  HoverConfig hover;                          ///< parameters hover/<field>

  void validate() const;
  /// The grasp pipeline's settings from the fields above.
  pipeline::PipelineConfig pipeline_config() const;
};

/// clearbag_sim_node (the stand-in robot and camera).
struct SimNodeConfig {
  double joint_state_rate_hz = 100.0;    ///< [Hz] (> 0), Sawyer's default
  double camera_rate_hz = 30.0;          ///< [Hz] (> 0), the RealSense rate used in the paper
  int width_px = 1280, height_px = 720;  ///< camera image size [px]
  double command_timeout_s =
      0.2;       ///< stop integrating when commands stop for this long [s], as Sawyer
  int seed = 0;  ///< scene seed
  std::string color_topic = "/camera/color/image_raw";
  std::string depth_topic = "/camera/aligned_depth_to_color/image_raw";  ///< registered to colour
  std::string info_topic = "/camera/color/camera_info";
  RosRobotConfig robot;  ///< topic names (rate and guard unused)
  /// world: mujoco: a new render every render_period_s of simulated time, the frames between are
  /// the latest render with fresh sensor noise (the sim trial's full fidelity camera) [s] (>= 0).
  double render_period_s = 0.5;
  /// world: mujoco, lock-step with the vision and control nodes (docs/ros.md, "Lock-step"): the
  /// clock stands after a frame until the control node echoes its proposals' stamp on
  /// proposals_ack_topic, and after a joint state until the command cycle with its stamp came.
  bool lockstep = false;
  double lockstep_timeout_s = 10.0;  ///< longest wait for an echo or a command [s wall] (> 0)
  std::string lockstep_frame_time_topic =
      "/clearbag/lockstep/frame_time";  ///< std_msgs/Float64 before each frame
  std::string proposals_ack_topic = "/clearbag/lockstep/proposals_received";

  void validate() const;
};

/// The robot cell from parameters: first the shared namespace /clearbag_cell, then nh's cell/
/// sub-namespace; in each, `file` (a cell JSON file, control::read_robot_cell) replaces the cell,
/// else `preset` (clearbag | paper, built with that namespace's tool_length_m) does, else
/// tool_length_m alone is set; then the single fields (table_z_m, grasp_z_m, floor_z_m,
/// lift_p_WE, workspace_min_W, workspace_max_W) override. Validated.
control::RobotCell load_robot_cell(const ::ros::NodeHandle& nh);

/// Scales every speed of the executor by velocity_scale in (0, 1]: its joint velocity limits and
/// its linear and angular speed caps, so the moves are stretched instead of clipped by the guard.
void scale_executor_speeds(control::ExecutorConfig& executor, double velocity_scale);

/// Readers: each field from the parameter of the same name in nh's namespace (nested structs in
/// sub-namespaces: camera/, camera_model/, robot/, robot/guard/), keeping the default when the
/// parameter is absent, then validate(). A parameter of the wrong type throws ConfigError naming
/// it.
VisionNodeConfig load_vision_node_config(const ::ros::NodeHandle& nh);
ControlNodeConfig load_control_node_config(const ::ros::NodeHandle& nh);
SimNodeConfig load_sim_node_config(const ::ros::NodeHandle& nh);

}  // namespace clearbag::ros

#pragma once
/// The calibration views on the robot: clearbag_control_node with behaviour "calibration_views"
/// drives the arm through the calibration pose list (calib/calibration_poses.hpp) and records,
/// at each pose once the arm is still, one camera frame and the arm's pose, in the folder form
/// `clearbag calibrate hand-eye --folder` reads (docs/calibration.md).
///
/// The behaviour is plain code (no ROS): the node runs it like the grasp, through the same
/// RosRobot command thread, command guard (velocity scale, joint limits, stale states) and safety
/// latch. The path is checked against the joint limits, the workspace box and the floor before
/// anything moves (at load, and again from the arm's angles on the first cycle); each move is a
/// HomingController toward the pose (a straight line in joint space at speed_ratio of the joint
/// speed limits). The gripper is never commanded: the board stays in the fingers.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/control/homing.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/ros/control_behaviour.hpp"

namespace clearbag::ros {

/// Parameters calibration_views/<field> of clearbag_control_node. validate() names the field.
struct CalibrationViewsConfig {
  std::string pose_file;                         ///< the pose list (required)
  std::string output_dir = "calibration_views";  ///< views.json + view_NN.png go here
  double speed_ratio = 0.1;                      ///< share of each joint's velocity limit, (0, 1]
  double gain_1_s = 1.0;                         ///< joint-space gain of each move [1/s] (> 0)
  double tolerance_rad = 0.005;  ///< at the pose when every joint is this close [rad] (> 0)
  double settle_s = 1.0;  ///< the arm must be still this long before the view is taken [s] (>= 0)
  /// "Still": every measured joint speed below this [rad/s] and no joint further than
  /// tolerance_rad from where the stillness began (> 0).
  double still_rad_s = 0.01;
  double move_timeout_s = 60.0;  ///< a pose not reached (and still) in this long fails [s] (> 0)
  double frame_timeout_s = 3.0;  ///< no camera frame this long after the request fails [s] (> 0)
  std::string color_topic = "/camera/color/image_raw";  ///< bgr8 or rgb8
  std::string info_topic = "/camera/color/camera_info";
  /// The ChArUco board the gripper holds, written into views.json (clearbag calibrate board).
  int board_squares_x = 7, board_squares_y = 5;
  double board_square_m = 0.025, board_marker_m = 0.018;

  void validate() const;
};

/// Where the views go. record() is called every cycle while the arm is still at a pose, until it
/// returns something other than kPending; it must not block for long (the arm is held at zero
/// velocity meanwhile by the command thread).
class ViewSink {
 public:
  enum class Status { kPending, kRecorded, kFailed };
  virtual ~ViewSink() = default;
  /// Pose `index` (from 0): the arm is still at joint angles `state.q_rad`, its flange at X_WH.
  /// On kFailed, `why` says why.
  virtual Status record(std::size_t index, const JointState& state, const Eigen::Isometry3d& X_WH,
                        std::string& why) = 0;
  /// A new run begins (its first cycle, after the path check): forget the views of the previous
  /// run. Throws InputError when the views cannot be written.
  virtual void restart() = 0;
};

enum class CalibrationPhase : std::uint8_t {
  kMoving,     ///< toward the current pose
  kSettling,   ///< at the pose, waiting until still for settle_s
  kRecording,  ///< waiting for the view
  kDone,       ///< every view recorded; holds still
  kRefused,    ///< the path from the arm's angles was refused before any motion
  kFailed,     ///< a pose not reached in time or a view not recorded; holds still
};
/// "moving", "settling", "recording", "done", "refused", "failed".
const char* to_string(CalibrationPhase phase);

class CalibrationViewsBehaviour final : public ControlBehaviour {
 public:
  /// The poses must have passed check_calibration_path (without the arm's angles); the first
  /// step checks again from the arm's angles. `limits`: the controller's velocity limits, joint
  /// margin and floor (the floor is the cell's). Throws ConfigError for a bad config.
  CalibrationViewsBehaviour(const control::ArmModel& model, const control::RobotCell& cell,
                            std::vector<JointVector> poses, const CalibrationViewsConfig& config,
                            const control::ControllerConfig& limits, ViewSink& sink);

  JointVector step(const JointState& state, const std::vector<ProposalSet>& arrived, double dt_s,
                   Robot& robot) override;
  std::string name() const override { return "calibration_views"; }

  CalibrationPhase phase() const { return phase_; }
  /// The pose being visited (from 0); poses().size() once done.
  std::size_t pose_index() const { return index_; }
  std::size_t views_recorded() const { return recorded_; }
  const std::vector<JointVector>& poses() const { return poses_; }
  /// Why the run was refused or failed ("" otherwise).
  const std::string& failure() const { return failure_; }
  bool finished() const;

 private:
  JointVector move(const JointState& state, double dt_s);
  void settle(const JointState& state);
  void record(const JointState& state);

  control::ArmModel model_;
  control::RobotCell cell_;
  std::vector<JointVector> poses_;
  CalibrationViewsConfig config_;
  std::vector<control::HomingController> moves_;  ///< one per pose
  ViewSink& sink_;
  bool checked_ = false;
  CalibrationPhase phase_ = CalibrationPhase::kMoving;
  std::size_t index_ = 0, recorded_ = 0;
  double phase_start_s_ = 0.0, still_since_s_ = 0.0;
  JointVector q_still_ = JointVector::Zero();
  std::string failure_;
};

}  // namespace clearbag::ros

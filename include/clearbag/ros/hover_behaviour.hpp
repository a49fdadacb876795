#pragma once
/// The hover check on the robot: clearbag_control_node with behaviour "hover" moves the
/// fingertips (the tool point E) height_m above a given table point, pointing down, slowly, and
/// reports where they ended and how far that is from the target (docs/calibration.md, section 4).
/// The point is the one `clearbag calibrate hover --pixel U V` prints for a pixel (p_W_table_m):
/// with a right calibration the fingertips then hang straight above the mark the pixel shows.
///
/// The move is calib::ToolMove (the grasp executor's cubic + SO(3) path tracked by the PD
/// controller), run through the node's command thread, guard and safety latch; a target outside
/// the robot cell's workspace box or below its floor is refused before anything moves.

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "clearbag/calib/tool_moves.hpp"
#include "clearbag/control/robot_cell.hpp"
#include "clearbag/ros/control_behaviour.hpp"

namespace clearbag::ros {

/// Parameters hover/<field> of clearbag_control_node. validate() names the field.
struct HoverConfig {
  Eigen::Vector3d p_W_table{0.545, 0.086, -0.028};  ///< the table point in W [m]
  double height_m = 0.05;                           ///< the fingertips this far above it [m] (> 0)
  double max_linear_speed_m_s = 0.05;               ///< [m/s] (> 0)
  double max_angular_speed_rad_s = 0.2;             ///< [rad/s] (> 0)
  double settle_s = 3.0;  ///< after the trajectory, to converge [s] (>= 0)
  void validate() const;
};

enum class HoverPhase : std::uint8_t { kMoving, kReached, kRefused, kFailed };
/// "moving", "reached", "refused", "failed".
const char* to_string(HoverPhase phase);

class HoverBehaviour final : public ControlBehaviour {
 public:
  /// velocity_scale: the share of the joint speed limits (the guard's). Throws ConfigError.
  HoverBehaviour(const control::ArmModel& model, const control::RobotCell& cell,
                 const HoverConfig& config, double velocity_scale);
  JointVector step(const JointState& state, const std::vector<ProposalSet>& arrived, double dt_s,
                   Robot& robot) override;
  std::string name() const override { return "hover"; }

  HoverPhase phase() const { return phase_; }
  bool finished() const { return phase_ != HoverPhase::kMoving; }
  /// The fingertip target: height_m above the table point [m].
  Eigen::Vector3d p_WE_target() const;
  /// Where the fingertips ended (measured) minus the target [m] (zero before the end).
  Eigen::Vector3d offset() const { return offset_; }
  /// For people: the target, the end point and the offset, or why it was refused or failed.
  const std::string& report() const { return report_; }

 private:
  control::ArmModel model_;
  control::RobotCell cell_;
  HoverConfig config_;
  calib::ToolMoveOptions options_;
  std::optional<calib::ToolMove> move_;
  HoverPhase phase_ = HoverPhase::kMoving;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  std::string report_;
};

}  // namespace clearbag::ros

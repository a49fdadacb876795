#pragma once
/// Conversions between ROS 1 messages and clearbag's own types. Pure functions: no node handle,
/// no master. Everything that crosses the ROS boundary goes through here, so that the vision and
/// control code never see a ROS type.
///
/// Units as in clearbag: metres, radians, seconds; depth in metres as float inside clearbag and in
/// millimetres (16UC1) or metres (32FC1) on the wire.

#include <clearbag_msgs/GraspProposalArray.h>
#include <clearbag_msgs/GripperCommand.h>
#include <intera_core_msgs/JointCommand.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/core/robot.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag::ros {

/// Sawyer's arm joint names, in clearbag's JointVector order.
inline const std::array<std::string, kArmDof> kSawyerJointNames = {
    "right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"};

/// A colour image message (bgr8, rgb8, bgra8, rgba8 or mono8) as an owned CV_8UC3 BGR image.
/// Throws InputError naming `topic` for other encodings, an empty image or a data size that does
/// not match width x height x step.
cv::Mat color_from_message(const sensor_msgs::Image& msg, const std::string& topic);

/// A depth image message as metres (CV_32FC1, 0 = no reading). Accepts 16UC1 / mono16 millimetres
/// (the RealSense format) and 32FC1 metres (NaN, inf, negative values and values past 65.535 m,
/// the 16-bit form's range, become 0 = no reading). Throws InputError naming `topic` otherwise.
cv::Mat depth_from_message(const sensor_msgs::Image& msg, const std::string& topic);

/// Pinhole intrinsics from a CameraInfo's K matrix, size and distortion D (plumb_bob, k1 k2 p1 p2
/// k3); nullopt when K is all zero (uncalibrated). Throws InputError naming `topic` when K or D is
/// not finite, the focal lengths are not positive, or D is of a model that cannot be undistorted.
std::optional<PinholeIntrinsics> intrinsics_from_message(const sensor_msgs::CameraInfo& msg,
                                                         const std::string& topic);

/// An RGB-D frame from a colour message, an optional depth message (registered to the colour:
/// same size) and optional camera info. stamp_s and frame_id are the colour header's. The frame is
/// validated (validate_frame); InputError names the topic at fault. With require_registered_depth
/// (the pinhole model), depth whose frame_id differs from the colour's (both set) or whose size
/// differs is refused with a message that names the aligned topic.
RgbdFrame frame_from_messages(const sensor_msgs::Image& color, const sensor_msgs::Image* depth,
                              const sensor_msgs::CameraInfo* info, const std::string& topic,
                              bool require_registered_depth = false);

/// An image message from a CV_8UC3 BGR (encoding "bgr8"), CV_16UC1 ("16UC1") or CV_32FC1
/// ("32FC1") matrix. Throws InputError for other types.
sensor_msgs::Image image_to_message(const cv::Mat& image, double stamp_s,
                                    const std::string& frame_id);

/// A CameraInfo for a pinhole image (plumb_bob with K's distortion).
sensor_msgs::CameraInfo camera_info_to_message(const PinholeIntrinsics& K, double stamp_s,
                                               const std::string& frame_id);

/// Why a joint state message was not accepted.
enum class JointStateError {
  kNone = 0,
  kMissingJoint,  ///< a right_j* name is absent
  kSizeMismatch,  ///< position (or non-empty velocity) array is shorter than names
  kNonFinite,     ///< a position or velocity of an arm joint is NaN or inf
};
const char* to_string(JointStateError e);

/// The arm joints of a sensor_msgs/JointState, looked up by name (Sawyer's message also carries
/// head_pan, and the order is not guaranteed). stamp_s is the header stamp. Missing velocities
/// read as zero. Returns nullopt and sets *error when the message cannot be used.
std::optional<JointState> joint_state_from_message(const sensor_msgs::JointState& msg,
                                                   JointStateError* error = nullptr);

/// The inverse, for the simulated robot: names right_j0..right_j6, positions and velocities.
sensor_msgs::JointState joint_state_to_message(const JointState& state);

/// A Sawyer velocity-mode command (mode VELOCITY_MODE, names right_j0..right_j6, velocity filled,
/// the other arrays empty) with header stamp stamp_s.
intera_core_msgs::JointCommand velocity_command_message(const JointVector& qdot_rad_s,
                                                        double stamp_s);

/// The velocities of a JointCommand in VELOCITY_MODE, by name. nullopt when the mode is not
/// VELOCITY_MODE, a joint is missing, or a value is not finite.
std::optional<JointVector> velocity_from_command(const intera_core_msgs::JointCommand& msg);

/// A plan result as a message. frame_id is the base frame W; image_frame_id the colour image's.
/// stamp_s goes into the header (rounded to 1 ns) and, exactly, into frame_stamp_s.
clearbag_msgs::GraspProposalArray proposals_to_message(const PlanResult& result,
                                                       const std::string& planner, double stamp_s,
                                                       const std::string& frame_id,
                                                       const std::string& image_frame_id);

/// The proposals of a message, best first. Proposals with a non-finite pixel, angle, score or
/// pose are left out and counted in *rejected (when given); an angle outside [0, pi) is wrapped.
/// stamp_s: the message's frame_stamp_s when it agrees with the header stamp within 1 us (the
/// exact double), else the header stamp.
std::vector<GraspProposal> proposals_from_message(const clearbag_msgs::GraspProposalArray& msg,
                                                  std::size_t* rejected = nullptr);

/// A gripper command as a message.
clearbag_msgs::GripperCommand gripper_command_to_message(const GripperCommand& command,
                                                         double stamp_s);

}  // namespace clearbag::ros

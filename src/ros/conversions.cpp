#include "clearbag/ros/conversions.hpp"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::ros {
namespace {

// Wraps the message's buffer as a cv::Mat of the given type after checking its size (no copy).
cv::Mat wrap_image(const sensor_msgs::Image& msg, int cv_type, int bytes_per_pixel,
                   const std::string& topic) {
  if (msg.width == 0 || msg.height == 0)
    throw InputError(topic + ": image is empty (" + std::to_string(msg.width) + "x" +
                     std::to_string(msg.height) + ")");
  if (msg.is_bigendian) throw InputError(topic + ": big-endian image data is not supported");
  const std::size_t min_step = static_cast<std::size_t>(msg.width) * bytes_per_pixel;
  if (msg.step < min_step) {
    std::ostringstream os;
    os << topic << ": step " << msg.step
       << " is smaller than width x bytes per pixel = " << min_step;
    throw InputError(os.str());
  }
  const std::size_t expected = static_cast<std::size_t>(msg.step) * msg.height;
  if (msg.data.size() != expected) {
    std::ostringstream os;
    os << topic << ": data holds " << msg.data.size()
       << " bytes, expected step x height = " << expected << " (" << msg.width << "x" << msg.height
       << ", " << msg.encoding << ")";
    throw InputError(os.str());
  }
  return cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), cv_type,
                 const_cast<std::uint8_t*>(msg.data.data()), msg.step);
}

double to_sec(const ::ros::Time& t) { return t.toSec(); }

::ros::Time from_sec(double s) {
  // ros::Time rejects negative times; clamp so a bad stamp cannot throw in a control loop.
  return (std::isfinite(s) && s > 0.0) ? ::ros::Time(s) : ::ros::Time(0, 0);
}

}  // namespace

cv::Mat color_from_message(const sensor_msgs::Image& msg, const std::string& topic) {
  const std::string& e = msg.encoding;
  cv::Mat out;
  if (e == "bgr8") {
    wrap_image(msg, CV_8UC3, 3, topic).copyTo(out);
  } else if (e == "rgb8") {
    cv::cvtColor(wrap_image(msg, CV_8UC3, 3, topic), out, cv::COLOR_RGB2BGR);
  } else if (e == "bgra8") {
    cv::cvtColor(wrap_image(msg, CV_8UC4, 4, topic), out, cv::COLOR_BGRA2BGR);
  } else if (e == "rgba8") {
    cv::cvtColor(wrap_image(msg, CV_8UC4, 4, topic), out, cv::COLOR_RGBA2BGR);
  } else if (e == "mono8" || e == "8UC1") {
    cv::cvtColor(wrap_image(msg, CV_8UC1, 1, topic), out, cv::COLOR_GRAY2BGR);
  } else {
    throw InputError(topic + ": colour encoding '" + e +
                     "' is not supported (expected bgr8, rgb8, bgra8, rgba8 or mono8)");
  }
  return out;
}

cv::Mat depth_from_message(const sensor_msgs::Image& msg, const std::string& topic) {
  const std::string& e = msg.encoding;
  if (e == "16UC1" || e == "mono16") {
    cv::Mat m;
    wrap_image(msg, CV_16UC1, 2, topic).convertTo(m, CV_32F, 1e-3);
    return m;
  }
  if (e == "32FC1") {
    // No depth sensor reads past what its 16-bit millimetre form can hold (65.535 m): a value
    // beyond it, like NaN, inf or a negative one, is no reading.
    constexpr float kMaxDepthM = 65.535f;
    cv::Mat m = wrap_image(msg, CV_32FC1, 4, topic).clone();
    for (int r = 0; r < m.rows; ++r) {
      float* row = m.ptr<float>(r);
      for (int c = 0; c < m.cols; ++c)
        if (!(row[c] >= 0.f && row[c] <= kMaxDepthM)) row[c] = 0.f;
    }
    return m;
  }
  throw InputError(topic + ": depth encoding '" + e +
                   "' is not supported (expected 16UC1 millimetres or 32FC1 metres)");
}

std::optional<PinholeIntrinsics> intrinsics_from_message(const sensor_msgs::CameraInfo& msg,
                                                         const std::string& topic) {
  bool all_zero = true;
  for (double k : msg.K) {
    if (!std::isfinite(k)) throw InputError(topic + ": camera_info K has a non-finite entry");
    if (k != 0.0) all_zero = false;
  }
  if (all_zero) return std::nullopt;
  PinholeIntrinsics K;
  K.fx = msg.K[0];
  K.fy = msg.K[4];
  K.cx = msg.K[2];
  K.cy = msg.K[5];
  K.width = static_cast<int>(msg.width);
  K.height = static_cast<int>(msg.height);
  // plumb_bob (OpenCV's k1 k2 p1 p2 k3); RealSense's "inverse_brown_conrady" with the same five.
  // Any other model, or more terms than five, cannot be undistorted here: refused.
  const std::string& dm = msg.distortion_model;
  const bool known =
      dm.empty() || dm == "plumb_bob" || dm == "inverse_brown_conrady" || dm == "brown_conrady";
  bool any = false;
  for (double d : msg.D) any |= d != 0.0;
  if (any && (!known || msg.D.size() > 5))
    throw InputError(topic + ": distortion model '" + dm + "' with " +
                     std::to_string(msg.D.size()) +
                     " coefficients is not supported (plumb_bob with 5 or fewer)");
  for (std::size_t i = 0; i < msg.D.size() && i < 5; ++i) {
    if (!std::isfinite(msg.D[i]))
      throw InputError(topic + ": camera_info D has a non-finite entry");
    K.distortion[i] = msg.D[i];
  }
  try {
    K.validate();
  } catch (const InputError& e) {
    throw InputError(topic + ": " + e.what());
  }
  return K;
}

RgbdFrame frame_from_messages(const sensor_msgs::Image& color, const sensor_msgs::Image* depth,
                              const sensor_msgs::CameraInfo* info, const std::string& topic,
                              bool require_registered_depth) {
  if (depth && require_registered_depth) {
    // Depth registered to colour has the colour's pixel grid and optical frame (realsense2_camera's
    // aligned_depth_to_color); its raw depth stream has its own frame and, often, size.
    const std::string& cf = color.header.frame_id;
    const std::string& df = depth->header.frame_id;
    std::ostringstream os;
    if (!cf.empty() && !df.empty() && cf != df)
      os << "depth frame '" << df << "' is not the colour frame '" << cf << "'";
    else if (depth->width != color.width || depth->height != color.height)
      os << "depth is " << depth->width << "x" << depth->height << ", colour " << color.width << "x"
         << color.height;
    if (!os.str().empty())
      throw InputError(topic + ": depth not registered to colour: " + os.str() +
                       "; with the pinhole model use depth aligned to colour (realsense2_camera "
                       "align_depth:=true, "
                       "/camera/aligned_depth_to_color/image_raw)");
  }
  RgbdFrame frame;
  frame.frame_id = color.header.frame_id;
  frame.color_bgr = color_from_message(color, topic + " (colour)");
  if (depth) frame.depth_m = depth_from_message(*depth, topic + " (depth)");
  frame.stamp_s = to_sec(color.header.stamp);
  if (info) {
    frame.intrinsics = intrinsics_from_message(*info, topic + " (camera_info)");
    if (frame.intrinsics &&
        (frame.intrinsics->width != frame.width() || frame.intrinsics->height != frame.height())) {
      std::ostringstream os;
      os << topic << " (camera_info): intrinsics are for " << frame.intrinsics->width << "x"
         << frame.intrinsics->height << " but the colour image is " << frame.width() << "x"
         << frame.height();
      throw InputError(os.str());
    }
  }
  validate_frame(frame, topic);
  return frame;
}

sensor_msgs::Image image_to_message(const cv::Mat& image, double stamp_s,
                                    const std::string& frame_id) {
  sensor_msgs::Image msg;
  msg.header.stamp = from_sec(stamp_s);
  msg.header.frame_id = frame_id;
  switch (image.type()) {
    case CV_8UC3:
      msg.encoding = "bgr8";
      break;
    case CV_16UC1:
      msg.encoding = "16UC1";
      break;
    case CV_32FC1:
      msg.encoding = "32FC1";
      break;
    default:
      throw InputError("image_to_message: unsupported OpenCV type " + std::to_string(image.type()) +
                       " (expected CV_8UC3, CV_16UC1 or CV_32FC1)");
  }
  msg.height = static_cast<std::uint32_t>(image.rows);
  msg.width = static_cast<std::uint32_t>(image.cols);
  msg.is_bigendian = 0;
  const std::size_t row_bytes = image.cols * image.elemSize();
  msg.step = static_cast<std::uint32_t>(row_bytes);
  msg.data.resize(row_bytes * image.rows);
  for (int r = 0; r < image.rows; ++r)
    std::memcpy(msg.data.data() + r * row_bytes, image.ptr(r), row_bytes);
  return msg;
}

sensor_msgs::CameraInfo camera_info_to_message(const PinholeIntrinsics& K, double stamp_s,
                                               const std::string& frame_id) {
  sensor_msgs::CameraInfo msg;
  msg.header.stamp = from_sec(stamp_s);
  msg.header.frame_id = frame_id;
  msg.width = static_cast<std::uint32_t>(K.width);
  msg.height = static_cast<std::uint32_t>(K.height);
  msg.distortion_model = "plumb_bob";
  msg.D.assign(K.distortion.begin(), K.distortion.end());
  msg.K = {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0};
  msg.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  msg.P = {K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return msg;
}

const char* to_string(JointStateError e) {
  switch (e) {
    case JointStateError::kNone:
      return "none";
    case JointStateError::kMissingJoint:
      return "missing_joint";
    case JointStateError::kSizeMismatch:
      return "size_mismatch";
    case JointStateError::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

std::optional<JointState> joint_state_from_message(const sensor_msgs::JointState& msg,
                                                   JointStateError* error) {
  auto fail = [&](JointStateError e) {
    if (error) *error = e;
    return std::optional<JointState>{};
  };
  if (msg.position.size() < msg.name.size()) return fail(JointStateError::kSizeMismatch);
  const bool has_velocity = !msg.velocity.empty();
  if (has_velocity && msg.velocity.size() < msg.name.size())
    return fail(JointStateError::kSizeMismatch);
  JointState state;
  state.stamp_s = to_sec(msg.header.stamp);
  for (int j = 0; j < kArmDof; ++j) {
    std::size_t i = 0;
    while (i < msg.name.size() && msg.name[i] != kSawyerJointNames[j]) ++i;
    if (i == msg.name.size()) return fail(JointStateError::kMissingJoint);
    const double q = msg.position[i];
    const double qdot = has_velocity ? msg.velocity[i] : 0.0;
    if (!std::isfinite(q) || !std::isfinite(qdot)) return fail(JointStateError::kNonFinite);
    state.q_rad[j] = q;
    state.qdot_rad_s[j] = qdot;
  }
  if (error) *error = JointStateError::kNone;
  return state;
}

sensor_msgs::JointState joint_state_to_message(const JointState& state) {
  sensor_msgs::JointState msg;
  msg.header.stamp = from_sec(state.stamp_s);
  for (int j = 0; j < kArmDof; ++j) {
    msg.name.push_back(kSawyerJointNames[j]);
    msg.position.push_back(state.q_rad[j]);
    msg.velocity.push_back(state.qdot_rad_s[j]);
    msg.effort.push_back(0.0);
  }
  return msg;
}

intera_core_msgs::JointCommand velocity_command_message(const JointVector& qdot_rad_s,
                                                        double stamp_s) {
  intera_core_msgs::JointCommand msg;
  msg.header.stamp = from_sec(stamp_s);
  msg.mode = intera_core_msgs::JointCommand::VELOCITY_MODE;
  for (int j = 0; j < kArmDof; ++j) {
    msg.names.push_back(kSawyerJointNames[j]);
    msg.velocity.push_back(qdot_rad_s[j]);
  }
  return msg;
}

std::optional<JointVector> velocity_from_command(const intera_core_msgs::JointCommand& msg) {
  if (msg.mode != intera_core_msgs::JointCommand::VELOCITY_MODE) return std::nullopt;
  if (msg.velocity.size() < msg.names.size()) return std::nullopt;
  JointVector qdot;
  for (int j = 0; j < kArmDof; ++j) {
    std::size_t i = 0;
    while (i < msg.names.size() && msg.names[i] != kSawyerJointNames[j]) ++i;
    if (i == msg.names.size() || !std::isfinite(msg.velocity[i])) return std::nullopt;
    qdot[j] = msg.velocity[i];
  }
  return qdot;
}

clearbag_msgs::GraspProposalArray proposals_to_message(const PlanResult& result,
                                                       const std::string& planner, double stamp_s,
                                                       const std::string& frame_id,
                                                       const std::string& image_frame_id) {
  clearbag_msgs::GraspProposalArray msg;
  msg.header.stamp = from_sec(stamp_s);
  msg.frame_stamp_s = stamp_s;
  msg.header.frame_id = frame_id;
  msg.planner = planner;
  msg.no_grasp_reason = result.no_grasp_reason;
  for (const GraspProposal& p : result.proposals) {
    clearbag_msgs::GraspProposal m;
    m.header = msg.header;
    m.planner = planner;
    m.image_frame_id = image_frame_id;
    m.u_px = p.uv_px.x();
    m.v_px = p.uv_px.y();
    m.theta_image_rad = p.theta_image_rad;
    m.has_score = p.score.has_value();
    m.score = p.score.value_or(0.0);
    m.has_pose = p.pose.has_value();
    if (p.pose) {
      m.p_WG.x = p.pose->p_WG.x();
      m.p_WG.y = p.pose->p_WG.y();
      m.p_WG.z = p.pose->p_WG.z();
      m.theta_rad = p.pose->theta_rad;
    }
    msg.proposals.push_back(std::move(m));
  }
  return msg;
}

std::vector<GraspProposal> proposals_from_message(const clearbag_msgs::GraspProposalArray& msg,
                                                  std::size_t* rejected) {
  std::vector<GraspProposal> out;
  std::size_t bad = 0;
  // The double stamp when it is the header's (within 1 us): exact where the camera's times are
  // not whole nanoseconds (the simulation), and never a stamp from elsewhere.
  const bool exact_stamp = std::isfinite(msg.frame_stamp_s) &&
                           std::abs(msg.frame_stamp_s - to_sec(msg.header.stamp)) < 1e-6;
  for (const clearbag_msgs::GraspProposal& m : msg.proposals) {
    const bool finite_image = std::isfinite(m.u_px) && std::isfinite(m.v_px) &&
                              std::isfinite(m.theta_image_rad) &&
                              (!m.has_score || std::isfinite(m.score));
    const bool finite_pose = !m.has_pose || (std::isfinite(m.p_WG.x) && std::isfinite(m.p_WG.y) &&
                                             std::isfinite(m.p_WG.z) && std::isfinite(m.theta_rad));
    if (!finite_image || !finite_pose) {
      ++bad;
      continue;
    }
    GraspProposal p;
    p.uv_px = {m.u_px, m.v_px};
    p.theta_image_rad = wrap_half_turn(m.theta_image_rad);
    if (m.has_score) p.score = m.score;
    if (m.has_pose) p.pose = GraspPose{{m.p_WG.x, m.p_WG.y, m.p_WG.z}, wrap_half_turn(m.theta_rad)};
    p.stamp_s = exact_stamp && m.header.stamp == msg.header.stamp ? msg.frame_stamp_s
                                                                  : to_sec(m.header.stamp);
    out.push_back(p);
  }
  if (rejected) *rejected += bad;
  return out;
}

clearbag_msgs::GripperCommand gripper_command_to_message(const GripperCommand& command,
                                                         double stamp_s) {
  clearbag_msgs::GripperCommand msg;
  msg.header.stamp = from_sec(stamp_s);
  msg.opening_m = command.opening_m;
  msg.max_force_n = command.max_force_n;
  return msg;
}

}  // namespace clearbag::ros

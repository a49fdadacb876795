// The ROS message conversions (ros/conversions.hpp, ros/intera_gripper.hpp): a colour image, a
// depth image, camera info, a joint state and the gripper's IO status, decoded from the input
// (ros_codec.hpp; a part that does not decode is left out). Whatever converts is valid (a
// validated RgbdFrame, finite joint values, positive focal lengths, finite gripper readings), and
// converting it back to a message and again gives the same values.
#include <cmath>
#include <cstring>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/intera_gripper.hpp"
#include "fuzz_util.hpp"
#include "ros_codec.hpp"

using namespace clearbag;
namespace cbros = clearbag::ros;

namespace {
bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

void check_images(const std::string& color_bytes, const std::string& depth_bytes,
                  const std::string& info_bytes) {
  fuzz::Reader rc(color_bytes), rd(depth_bytes), ri(info_bytes);
  const sensor_msgs::Image color = fuzz::read_image(rc);
  const sensor_msgs::Image depth = fuzz::read_image(rd);
  const sensor_msgs::CameraInfo info = fuzz::read_camera_info(ri);
  if (!rc.ok()) return;
  // Each conversion alone: a value or an InputError.
  try {
    const cv::Mat c = cbros::color_from_message(color, "/color");
    FUZZ_CHECK(c.type() == CV_8UC3 && c.cols == int(color.width) && c.rows == int(color.height));
    FUZZ_CHECK(same_mat(cbros::color_from_message(cbros::image_to_message(c, 0, "cam"), "/rt"), c));
  } catch (const InputError&) {
  }
  if (rd.ok()) {
    try {
      const cv::Mat d = cbros::depth_from_message(depth, "/depth");
      FUZZ_CHECK(d.type() == CV_32FC1);
      double lo = 0, hi = 0;
      cv::minMaxLoc(d, &lo, &hi);
      FUZZ_CHECK(cv::checkRange(d) && lo >= 0);
      FUZZ_CHECK(
          same_mat(cbros::depth_from_message(cbros::image_to_message(d, 0, "cam"), "/rt"), d));
    } catch (const InputError&) {
    }
  }
  if (ri.ok()) {
    try {
      if (const auto K = cbros::intrinsics_from_message(info, "/info")) {
        FUZZ_CHECK(std::isfinite(K->fx) && K->fx > 0 && std::isfinite(K->fy) && K->fy > 0);
        FUZZ_CHECK(std::isfinite(K->cx) && std::isfinite(K->cy));
        const auto back =
            cbros::intrinsics_from_message(cbros::camera_info_to_message(*K, 0, "c"), "/rt");
        FUZZ_CHECK(back && back->fx == K->fx && back->fy == K->fy && back->cx == K->cx &&
                   back->cy == K->cy && back->width == K->width && back->height == K->height);
      }
    } catch (const InputError&) {
    }
  }
  // The frame of all three.
  try {
    const RgbdFrame f = cbros::frame_from_messages(color, rd.ok() ? &depth : nullptr,
                                                   ri.ok() ? &info : nullptr, "/camera");
    validate_frame(f, "fuzz");  // throws (uncaught: a crash) on a bad frame
    FUZZ_CHECK(std::isfinite(f.stamp_s));
  } catch (const InputError&) {
  }
}

void check_joint_state(const std::string& bytes) {
  fuzz::Reader r(bytes);
  const sensor_msgs::JointState msg = fuzz::read_joint_state(r);
  if (!r.ok()) return;
  cbros::JointStateError error = cbros::JointStateError::kNone;
  const auto js = cbros::joint_state_from_message(msg, &error);
  FUZZ_CHECK(js.has_value() == (error == cbros::JointStateError::kNone));
  if (!js) return;
  FUZZ_CHECK(js->q_rad.allFinite() && js->qdot_rad_s.allFinite() && std::isfinite(js->stamp_s));
  const auto back = cbros::joint_state_from_message(cbros::joint_state_to_message(*js));
  FUZZ_CHECK(back && back->q_rad == js->q_rad && back->qdot_rad_s == js->qdot_rad_s);
}

void check_io_status(const std::string& bytes) {
  fuzz::Reader r(bytes);
  const intera_core_msgs::IODeviceStatus msg = fuzz::read_io_status(r);
  if (!r.ok()) return;
  const auto reading = cbros::intera_gripper_reading(msg);
  if (!reading) return;
  FUZZ_CHECK(!reading->opening_m || std::isfinite(*reading->opening_m));
  FUZZ_CHECK(!reading->force_n || std::isfinite(*reading->force_n));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = fuzz::unpack<5>(data, size);
  check_images(parts[0], parts[1], parts[2]);
  check_joint_state(parts[3]);
  check_io_status(parts[4]);
  return 0;
}

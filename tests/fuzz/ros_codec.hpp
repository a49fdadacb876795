// The bytes of the ROS conversions' fuzz target: the fields of the messages clearbag receives
// (colour and depth Image, CameraInfo, JointState, the gripper's IODeviceStatus) in ROS's own
// wire layout (little-endian, u32 length before strings and arrays) without headers but the stamp.
// Unlike roscpp's deserialiser, the reader bounds every length by the bytes left, so that the
// fuzzer exercises clearbag's conversions rather than a vector sized by a corrupt length.
#pragma once

#include <intera_core_msgs/IODeviceStatus.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <cstring>
#include <string>

namespace clearbag::fuzz {

class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  bool ok() const { return ok_; }
  template <class T>
  T pod() {
    T v{};
    if (!ok_ || b_.size() - pos_ < sizeof(T)) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string str() {
    const std::uint32_t n = pod<std::uint32_t>();
    if (!ok_ || b_.size() - pos_ < n) {
      ok_ = false;
      return {};
    }
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::vector<T> pods() {
    const std::uint32_t n = pod<std::uint32_t>();
    std::vector<T> v;
    if (!ok_ || (b_.size() - pos_) / sizeof(T) < n) {
      ok_ = false;
      return v;
    }
    v.resize(n);
    if (n) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::vector<std::string> strs() {
    const std::uint32_t n = pod<std::uint32_t>();
    std::vector<std::string> v;
    for (std::uint32_t i = 0; ok_ && i < n && pos_ < b_.size(); ++i) v.push_back(str());
    return v;
  }
  ::ros::Time time() {
    ::ros::Time t;
    t.sec = pod<std::uint32_t>();
    t.nsec = pod<std::uint32_t>() % 1000000000u;
    return t;
  }

 private:
  const std::string& b_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class Writer {
 public:
  template <class T>
  void pod(T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    out += s;
  }
  template <class T>
  void pods(const std::vector<T>& v) {
    pod<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void strs(const std::vector<std::string>& v) {
    pod<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    for (const auto& s : v) str(s);
  }
  void time(const ::ros::Time& t) {
    pod(t.sec);
    pod(t.nsec);
  }
  std::string out;
};

inline sensor_msgs::Image read_image(Reader& r) {
  sensor_msgs::Image m;
  m.header.stamp = r.time();
  m.height = r.pod<std::uint32_t>();
  m.width = r.pod<std::uint32_t>();
  m.encoding = r.str();
  m.is_bigendian = r.pod<std::uint8_t>();
  m.step = r.pod<std::uint32_t>();
  m.data = r.pods<std::uint8_t>();
  return m;
}
inline void write_image(Writer& w, const sensor_msgs::Image& m) {
  w.time(m.header.stamp);
  w.pod(m.height), w.pod(m.width), w.str(m.encoding), w.pod(m.is_bigendian), w.pod(m.step);
  w.pods(m.data);
}

inline sensor_msgs::CameraInfo read_camera_info(Reader& r) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = r.time();
  m.height = r.pod<std::uint32_t>();
  m.width = r.pod<std::uint32_t>();
  for (double& k : m.K) k = r.pod<double>();
  return m;
}
inline void write_camera_info(Writer& w, const sensor_msgs::CameraInfo& m) {
  w.time(m.header.stamp);
  w.pod(m.height), w.pod(m.width);
  for (double k : m.K) w.pod(k);
}

inline sensor_msgs::JointState read_joint_state(Reader& r) {
  sensor_msgs::JointState m;
  m.header.stamp = r.time();
  m.name = r.strs();
  m.position = r.pods<double>();
  m.velocity = r.pods<double>();
  m.effort = r.pods<double>();
  return m;
}
inline void write_joint_state(Writer& w, const sensor_msgs::JointState& m) {
  w.time(m.header.stamp);
  w.strs(m.name), w.pods(m.position), w.pods(m.velocity), w.pods(m.effort);
}

inline intera_core_msgs::IODeviceStatus read_io_status(Reader& r) {
  intera_core_msgs::IODeviceStatus m;
  m.time = r.time();
  m.device.name = r.str();
  m.device.status.tag = r.str();
  const std::uint32_t n = r.pod<std::uint32_t>();
  for (std::uint32_t i = 0; r.ok() && i < n && i < 64; ++i) {
    intera_core_msgs::IODataStatus s;
    s.name = r.str();
    s.format = r.str();
    s.data = r.str();
    s.status.tag = r.str();
    if (r.ok()) m.signals.push_back(s);
  }
  return m;
}
inline void write_io_status(Writer& w, const intera_core_msgs::IODeviceStatus& m) {
  w.time(m.time);
  w.str(m.device.name), w.str(m.device.status.tag);
  w.pod<std::uint32_t>(static_cast<std::uint32_t>(m.signals.size()));
  for (const auto& s : m.signals)
    w.str(s.name), w.str(s.format), w.str(s.data), w.str(s.status.tag);
}

}  // namespace clearbag::fuzz

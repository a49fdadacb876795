#include "clearbag/io/rgbd_frame.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag {

void validate_frame(const RgbdFrame& frame, const std::string& what) {
  if (frame.color_bgr.empty()) throw InputError(what + ": colour image is empty");
  if (frame.color_bgr.type() != CV_8UC3) {
    std::ostringstream os;
    os << what << ": colour image must be 8-bit 3-channel BGR, got OpenCV type "
       << frame.color_bgr.type() << " with " << frame.color_bgr.channels() << " channels";
    throw InputError(os.str());
  }
  if (frame.depth_m.empty()) return;
  if (frame.depth_m.type() != CV_32FC1)
    throw InputError(what + ": depth image must be CV_32FC1 metres, got OpenCV type " +
                     std::to_string(frame.depth_m.type()));
  if (frame.depth_m.size() != frame.color_bgr.size()) {
    std::ostringstream os;
    os << what << ": depth is " << frame.depth_m.cols << "x" << frame.depth_m.rows
       << " but colour is " << frame.color_bgr.cols << "x" << frame.color_bgr.rows;
    throw InputError(os.str());
  }
  // Vectorised check first (this runs on every frame); the slow scan only finds the culprit.
  if (cv::checkRange(frame.depth_m, true, nullptr, 0.0, std::numeric_limits<float>::max())) return;
  for (int r = 0; r < frame.depth_m.rows; ++r) {
    const float* row = frame.depth_m.ptr<float>(r);
    for (int c = 0; c < frame.depth_m.cols; ++c) {
      if (!std::isfinite(row[c]) || row[c] < 0.0f) {
        std::ostringstream os;
        os << what << ": depth at (u=" << c << ", v=" << r << ") is " << row[c]
           << " (expected a finite value >= 0 m; 0 = no reading)";
        throw InputError(os.str());
      }
    }
  }
}

cv::Mat depth_mm_to_m(const cv::Mat& depth_mm) {
  if (depth_mm.type() != CV_16UC1) throw InputError("depth_mm_to_m: expected CV_16UC1 millimetres");
  cv::Mat m;
  depth_mm.convertTo(m, CV_32F, 1e-3);
  return m;
}

cv::Mat depth_m_to_mm(const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1) throw InputError("depth_m_to_mm: expected CV_32FC1 metres");
  cv::Mat mm(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    auto* out = mm.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float v = in[c];
      out[c] = (std::isfinite(v) && v > 0.f)
                   ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(v * 1000.f)))
                   : 0;
    }
  }
  return mm;
}

}  // namespace clearbag

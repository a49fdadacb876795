#include "clearbag/ros/debug_overlay.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "clearbag/vision/overlay.hpp"

namespace clearbag::ros {

cv::Mat draw_overlay(const RgbdFrame& frame, const PlanResult& result, const std::string& caption) {
  cv::Mat out = vision::draw_proposals_overlay(frame.color_bgr, result,
                                               0.08 * std::max(frame.width(), frame.height()));
  const std::string text =
      result.found() ? caption : caption + " | no grasp: " + result.no_grasp_reason;
  cv::putText(out, text, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2,
              cv::LINE_AA);
  return out;
}

}  // namespace clearbag::ros

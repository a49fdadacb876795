#pragma once
/// The planner's picture, as in the paper's Fig. 2: contours in green, the ball circle, the target
/// as a red dot and the grasp angle as a cyan line.

#include <opencv2/core.hpp>

#include "clearbag/vision/classical_planner.hpp"

namespace clearbag::vision {

/// Draws detection (contours green, qualifying contours' centroids small green dots, ball circle
/// orange-yellow, rejected ball grey, best target red dot, its angle a cyan line 1.5 ball radii
/// long) over a copy of color_bgr (CV_8UC3). Small images are enlarged by an integer factor
/// first so the marks stay legible (output at least 640 px wide). Throws InputError for an
/// empty or non-BGR8 image.
cv::Mat draw_overlay(const cv::Mat& color_bgr, const ClassicalDetection& detection);

}  // namespace clearbag::vision

namespace clearbag::vision {

/// For any planner: the proposals of `result` over a copy of color_bgr (best as a red dot with a
/// cyan angle line of length_px, the others as small red dots), enlarged like draw_overlay.
cv::Mat draw_proposals_overlay(const cv::Mat& color_bgr, const PlanResult& result,
                               double length_px);

}  // namespace clearbag::vision

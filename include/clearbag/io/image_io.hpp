#pragma once
/// Image files at the edges: PNG/JPEG colour and 16-bit PNG depth in millimetres.

#include <opencv2/core.hpp>
#include <string>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag {

/// Reads a PNG or JPEG colour image as CV_8UC3 BGR (grey images are expanded, alpha dropped).
/// Throws InputError naming the path when the file is missing, unreadable or empty.
cv::Mat read_color_image(const std::string& path);

/// Reads a 16-bit single-channel PNG of depth in millimetres (0 = no reading) into metres
/// (CV_32FC1). Throws InputError naming the path when missing, unreadable or not 16-bit 1-channel.
cv::Mat read_depth_png_mm(const std::string& path);

/// Reads a frame from a colour file and an optional depth file (empty path = no depth). Checks
/// that the two have the same size.
RgbdFrame read_frame(const std::string& color_path, const std::string& depth_path = "");

/// Writes any image OpenCV can encode; throws InputError naming the path on failure.
void write_image(const std::string& path, const cv::Mat& image);

}  // namespace clearbag

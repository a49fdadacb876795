#pragma once
/// Image files at the edges: PNG/JPEG colour and 16-bit PNG depth in millimetres.

#include <opencv2/core.hpp>
#include <string>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag {

/// The most pixels an image read may have (2^26, e.g. 8192 x 8192: about 200 MB as BGR). A file
/// whose header claims more is refused before it is decoded.
inline constexpr long long kMaxImagePixels = 1ll << 26;

/// What an image file's header says, read without decoding it.
struct ImageHeader {
  enum class Format { kPng, kJpeg } format = Format::kPng;
  int width = 0, height = 0;  ///< [px]
};

/// Reads the header of a PNG (IHDR) or baseline/progressive JPEG (SOF marker). Throws InputError
/// naming the path when the file is missing, neither PNG nor JPEG, or its header is truncated.
ImageHeader read_image_header(const std::string& path);

/// Reads a PNG or JPEG colour image as CV_8UC3 BGR (grey images are expanded, alpha dropped).
/// Throws InputError naming the path when the file is missing, unreadable, empty, not PNG/JPEG,
/// or its header claims more than kMaxImagePixels pixels (checked before decoding).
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

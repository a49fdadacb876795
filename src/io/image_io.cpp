#include "clearbag/io/image_io.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag {

namespace {
cv::Mat read_any(const std::string& path, int flags) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  cv::Mat img;
  try {
    img = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.what() + ")");
  }
  if (img.empty()) throw InputError(path + ": cannot decode image (corrupt or not PNG/JPEG)");
  return img;
}
}  // namespace

cv::Mat read_color_image(const std::string& path) {
  cv::Mat img = read_any(path, cv::IMREAD_COLOR);  // BGR8, alpha dropped, grey expanded
  if (img.depth() != CV_8U) throw InputError(path + ": colour image is not 8-bit");
  return img;
}

cv::Mat read_depth_png_mm(const std::string& path) {
  cv::Mat img = read_any(path, cv::IMREAD_UNCHANGED);
  if (img.type() != CV_16UC1)
    throw InputError(path + ": depth must be a 16-bit single-channel PNG in millimetres, got " +
                     std::to_string(img.channels()) + " channel(s) of " +
                     (img.depth() == CV_8U ? "8-bit" : "non-16-bit") + " data");
  return depth_mm_to_m(img);
}

RgbdFrame read_frame(const std::string& color_path, const std::string& depth_path) {
  RgbdFrame f;
  f.color_bgr = read_color_image(color_path);
  if (!depth_path.empty()) {
    f.depth_m = read_depth_png_mm(depth_path);
    if (f.depth_m.size() != f.color_bgr.size())
      throw InputError(depth_path + ": depth is " + std::to_string(f.depth_m.cols) + "x" +
                       std::to_string(f.depth_m.rows) + " but colour " + color_path + " is " +
                       std::to_string(f.color_bgr.cols) + "x" + std::to_string(f.color_bgr.rows));
  }
  return f;
}

void write_image(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw InputError(path + ": refusing to write an empty image");
  bool ok = false;
  try {
    const auto parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    ok = cv::imwrite(path, image);
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot write image (" + e.what() + ")");
  }
  if (!ok) throw InputError(path + ": cannot write image");
}

}  // namespace clearbag

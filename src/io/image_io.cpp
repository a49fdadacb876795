#include "clearbag/io/image_io.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag {

namespace {
std::uint32_t big_endian(const unsigned char* b, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | b[i];
  return v;
}

// JPEG: the markers up to the first start of frame (SOF0..SOF15 but DHT C4, JPG C8, DAC CC), whose
// segment holds precision (1 byte), height and width (2 bytes each, big-endian).
bool jpeg_size(std::istream& in, ImageHeader* h) {
  unsigned char b[9];
  in.seekg(2);
  while (in.read(reinterpret_cast<char*>(b), 2)) {
    if (b[0] != 0xFF) return false;
    const unsigned char marker = b[1];
    if (marker == 0xFF) {  // fill byte: the marker follows
      in.seekg(-1, std::ios::cur);
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (marker == 0xD9 || marker == 0xDA) return false;  // end of image / scan before a frame
    if (!in.read(reinterpret_cast<char*>(b), 2)) return false;
    const std::uint32_t len = big_endian(b, 2);
    if (len < 2) return false;
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (len < 7 || !in.read(reinterpret_cast<char*>(b), 5)) return false;
      h->height = static_cast<int>(big_endian(b + 1, 2));
      h->width = static_cast<int>(big_endian(b + 3, 2));
      return true;
    }
    in.seekg(len - 2, std::ios::cur);
  }
  return false;
}

cv::Mat read_any(const std::string& path, int flags) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  const ImageHeader h = read_image_header(path);
  if (h.width <= 0 || h.height <= 0)
    throw InputError(path + ": image header gives an empty size " + std::to_string(h.width) + "x" +
                     std::to_string(h.height));
  if (static_cast<long long>(h.width) * h.height > kMaxImagePixels)
    throw InputError(path + ": image header claims " + std::to_string(h.width) + "x" +
                     std::to_string(h.height) + " pixels, more than the " +
                     std::to_string(kMaxImagePixels) + " this clearbag decodes");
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

ImageHeader read_image_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": file not found or unreadable");
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  const std::streamsize got = in.gcount();
  in.clear();
  ImageHeader h;
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (got >= 8 && std::memcmp(b, kPng, 8) == 0) {
    // The first chunk is IHDR: length (4), "IHDR", width (4), height (4), big-endian.
    if (got < 24 || std::memcmp(b + 12, "IHDR", 4) != 0)
      throw InputError(path + ": PNG file without an IHDR header (truncated or corrupt)");
    const std::uint32_t w = big_endian(b + 16, 4), hh = big_endian(b + 20, 4);
    if (w > 0x7fffffffu || hh > 0x7fffffffu)
      throw InputError(path + ": PNG header gives an invalid size");
    h.format = ImageHeader::Format::kPng;
    h.width = static_cast<int>(w);
    h.height = static_cast<int>(hh);
    return h;
  }
  if (got >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    h.format = ImageHeader::Format::kJpeg;
    if (!jpeg_size(in, &h))
      throw InputError(path + ": JPEG file without a frame header (truncated or corrupt)");
    return h;
  }
  throw InputError(path + ": not a PNG or JPEG file");
}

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

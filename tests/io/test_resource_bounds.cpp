// Inputs that would need absurd memory are refused, naming the file, before anything is
// allocated for them: .npy headers claiming too many elements (or a shape whose product
// overflows), image headers claiming too many pixels.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/image_io.hpp"
#include "clearbag/io/npy.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
namespace fs = std::filesystem;

namespace {
// An .npy file with the given header and payload bytes.
std::string npy_file(const fs::path& path, const std::string& descr, const std::string& shape,
                     std::size_t payload_bytes) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  out.put(static_cast<char>(header.size() & 0xff));
  out.put(static_cast<char>(header.size() >> 8));
  out << header << std::string(payload_bytes, '\0');
  return path.string();
}

std::string big_endian32(std::uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

// The signature and IHDR chunk of a PNG of w x h 8-bit RGB pixels, and nothing else.
std::string png_header(std::uint32_t w, std::uint32_t h) {
  return std::string("\x89PNG\r\n\x1a\n", 8) + big_endian32(13) + "IHDR" + big_endian32(w) +
         big_endian32(h) + std::string("\x08\x02\x00\x00\x00", 5) + big_endian32(0);
}

std::string write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}
}  // namespace

TEST(ResourceBounds, NpyHeaderClaimingATrillionElementsIsRefusedNamingTheFile) {
  const auto d = test::temp_dir("bounds_npy");
  const std::string p = npy_file(d / "huge.npy", "|u1", "(1000000, 1000000)", 16);
  const std::string msg = test::input_error([&] { npy::read(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("(1000000, 1000000)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than 4294967296 elements"), std::string::npos) << msg;
}

TEST(ResourceBounds, NpyShapeWhoseElementCountOverflowsIsRefusedNotReadAsEmpty) {
  // 2^62 x 4 bytes wraps to 0 in 64 bits: a reader multiplying blindly sees an empty payload.
  const auto d = test::temp_dir("bounds_npy_overflow");
  const std::string p = npy_file(d / "wrap.npy", "|u1", "(4611686018427387904, 4)", 0);
  const std::string msg = test::input_error([&] { npy::read(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("elements"), std::string::npos) << msg;
}

TEST(ResourceBounds, NpyShapeEntryBeyond64BitsIsRefusedNamingTheFile) {
  // 777777777777777777777774 > 2^64: a bad header (InputError), not std::out_of_range.
  const auto d = test::temp_dir("bounds_npy_dim");
  const std::string p = npy_file(d / "dim.npy", "<f8", "(2, 3, 777777777777777777777774,)", 0);
  const std::string msg = test::input_error([&] { npy::read(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("777777777777777777777774"), std::string::npos) << msg;
}

TEST(ResourceBounds, DataSetSessionWithOverflowingShapesIsRefused) {
  // 2^62 frames of 2 x 2 x 3 bytes and of 2 x 2 depth pixels: both products wrap to 0.
  const auto d = test::temp_dir("bounds_session");
  npy_file(d / "rgb_frames_0.npy", "|u1", "(4611686018427387904, 2, 2, 3)", 0);
  npy_file(d / "depth_frames_0.npy", "<u2", "(4611686018427387904, 2, 2)", 0);
  const std::string msg = test::input_error([&] { read_session(d.string(), 0, false); });
  EXPECT_NE(msg.find("rgb_frames_0.npy"), std::string::npos) << msg;
}

TEST(ResourceBounds, PngClaiming100000x100000PixelsIsRefusedBeforeDecoding) {
  const auto d = test::temp_dir("bounds_png");
  const std::string p = write(d / "huge.png", png_header(100000, 100000));
  std::string msg = test::input_error([&] { read_color_image(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("100000x100000"), std::string::npos) << msg;
  msg = test::input_error([&] { read_depth_png_mm(p); });
  EXPECT_NE(msg.find("100000x100000"), std::string::npos) << msg;
  const ImageHeader h = read_image_header(p);
  EXPECT_EQ(h.width, 100000);
  EXPECT_EQ(h.height, 100000);
}

TEST(ResourceBounds, JpegClaiming60000x60000PixelsIsRefusedBeforeDecoding) {
  const auto d = test::temp_dir("bounds_jpeg");
  // SOI, an APP0 segment to skip, then a baseline SOF0: precision 8, height, width, 3 components.
  const std::string jpeg = std::string("\xFF\xD8", 2) + std::string("\xFF\xE0\x00\x04\x00\x00", 6) +
                           std::string("\xFF\xC0\x00\x11\x08", 5) + "\xEA\x60" + "\xEA\x60" +
                           std::string(10, '\x01');
  const std::string p = write(d / "huge.jpg", jpeg);
  const std::string msg = test::input_error([&] { read_color_image(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("60000x60000"), std::string::npos) << msg;
}

TEST(ResourceBounds, RealPngAndJpegHeadersGiveTheirSizesAndOtherFormatsAreRefused) {
  const auto d = test::temp_dir("bounds_formats");
  const cv::Mat img(5, 7, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* name : {"a.png", "a.jpg"}) {
    const std::string p = (d / name).string();
    write_image(p, img);
    const ImageHeader h = read_image_header(p);
    EXPECT_EQ(h.width, 7) << name;
    EXPECT_EQ(h.height, 5) << name;
    EXPECT_EQ(read_color_image(p).size(), img.size()) << name;
  }
  const std::string bmp = (d / "a.bmp").string();
  cv::imwrite(bmp, img);
  const std::string msg = test::input_error([&] { read_color_image(bmp); });
  EXPECT_NE(msg.find("not a PNG or JPEG"), std::string::npos) << msg;
}

// Colour and depth image files into an RgbdFrame (io/image_io.hpp read_frame): the input packs
// the colour file and the depth file (fuzz_util.hpp's pack; an empty depth part = no depth).
// Whatever loads is a valid frame (8-bit BGR, depth finite in [0, 65.535] m and of the colour's
// size); writing both as PNG and reading them back gives the same pixels.
#include <cstring>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/image_io.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// Images the fuzzer may make that decode slowly (a few bytes of deflate can claim 2^26 pixels):
// those above this many pixels are only checked to load or be refused, not round-tripped.
constexpr long long kRoundTripMaxPixels = 1 << 20;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = fuzz::unpack<2>(data, size);
  const std::string color = fuzz::write_file("color.img", parts[0]);
  const std::string depth = parts[1].empty() ? "" : fuzz::write_file("depth.img", parts[1]);
  // Decoding is the slow part: skip inputs whose headers claim large images (the bound itself is
  // tested in tests/io), so that the fuzzer spends its time on the decoders and checks.
  for (const std::string& p : {color, depth}) {
    if (p.empty()) continue;
    try {
      const ImageHeader h = read_image_header(p);
      if (static_cast<long long>(h.width) * h.height > kRoundTripMaxPixels) return 0;
    } catch (const InputError&) {
    }
  }
  RgbdFrame f;
  try {
    f = read_frame(color, depth);
  } catch (const InputError&) {
    return 0;
  }
  validate_frame(f, "fuzz");  // throws (uncaught: a crash) on a bad frame
  FUZZ_CHECK(f.color_bgr.type() == CV_8UC3);
  FUZZ_CHECK(f.has_depth() == !depth.empty());
  const std::string color_out = (fuzz::scratch_dir() / "color_out.png").string();
  write_image(color_out, f.color_bgr);
  FUZZ_CHECK(same_mat(read_color_image(color_out), f.color_bgr));
  if (f.has_depth()) {
    FUZZ_CHECK(f.depth_m.type() == CV_32FC1 && f.depth_m.size() == f.color_bgr.size());
    double lo = 0, hi = 0;
    cv::minMaxLoc(f.depth_m, &lo, &hi);
    FUZZ_CHECK(lo >= 0 && hi <= 65.536);
    const std::string depth_out = (fuzz::scratch_dir() / "depth_out.png").string();
    write_image(depth_out, depth_m_to_mm(f.depth_m));
    FUZZ_CHECK(same_mat(read_depth_png_mm(depth_out), f.depth_m));
  }
  return 0;
}

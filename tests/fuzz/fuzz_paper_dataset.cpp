// The paper's data set loader (io/paper_dataset.hpp), one session: the input packs the colour,
// depth and label .npy files (fuzz_util.hpp's pack; an empty label part = no label file).
// Whatever loads has frames of one size, 8-bit BGR colour, finite non-negative depth, finite
// labels (one per frame or none); writing the session and reading it back gives it unchanged.
#include <cmath>
#include <cstring>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = fuzz::unpack<3>(data, size);
  const auto dir = fuzz::scratch_dir() / "session";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  fuzz::write_file("session/rgb_frames_0.npy", parts[0]);
  fuzz::write_file("session/depth_frames_0.npy", parts[1]);
  if (!parts[2].empty()) fuzz::write_file("session/grasp_targets_0.npy", parts[2]);
  Session s;
  try {
    s = read_session(dir.string(), 0, /*require_labels=*/false);
  } catch (const InputError&) {
    return 0;
  }
  FUZZ_CHECK(!s.frames.empty());
  FUZZ_CHECK(s.labels.empty() || s.labels.size() == s.frames.size());
  for (const RgbdFrame& f : s.frames) {
    FUZZ_CHECK(f.color_bgr.type() == CV_8UC3 && f.depth_m.type() == CV_32FC1);
    FUZZ_CHECK(f.color_bgr.size() == s.frames[0].color_bgr.size());
    validate_frame(f, "fuzz");  // throws (uncaught: a crash) on a bad frame
    double lo = 0, hi = 0;
    cv::minMaxLoc(f.depth_m, &lo, &hi);
    FUZZ_CHECK(lo >= 0 && hi <= 65.536);
  }
  for (const GraspLabel& l : s.labels)
    FUZZ_CHECK(std::isfinite(l.u_px) && std::isfinite(l.v_px) && std::isfinite(l.theta_deg));
  const auto out = fuzz::scratch_dir() / "session_out";
  std::filesystem::remove_all(out);
  write_session(out.string(), s);
  const Session t = read_session(out.string(), 0, false);
  FUZZ_CHECK(t.frames.size() == s.frames.size() && t.labels.size() == s.labels.size());
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    FUZZ_CHECK(same_mat(t.frames[i].color_bgr, s.frames[i].color_bgr));
    FUZZ_CHECK(same_mat(t.frames[i].depth_m, s.frames[i].depth_m));
  }
  for (std::size_t i = 0; i < s.labels.size(); ++i)
    FUZZ_CHECK(std::memcmp(&t.labels[i], &s.labels[i], sizeof(GraspLabel)) == 0);
  return 0;
}

#include "clearbag/io/paper_dataset.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <regex>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/npy.hpp"

namespace clearbag {

namespace fs = std::filesystem;

namespace {
std::string session_file(const std::string& dir, const char* stem, int k) {
  return (fs::path(dir) / (std::string(stem) + "_" + std::to_string(k) + ".npy")).string();
}

// A session index of digits, at most kMaxSessionIndex; nullopt when it is larger (std::stoi would
// throw out_of_range past int, and a range up to a huge index would fill memory).
std::optional<int> session_index(const std::string& digits) {
  int k = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
  if (ec != std::errc() || end != digits.data() + digits.size() || k > kMaxSessionIndex)
    return std::nullopt;
  return k;
}
}  // namespace

std::vector<int> list_sessions(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": data set folder not found");
  static const std::regex re(R"(rgb_frames_(\d+)\.npy)");
  std::vector<int> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, re)) continue;
    const auto k = session_index(m[1].str());
    if (!k)
      throw InputError(e.path().string() + ": session index past " +
                       std::to_string(kMaxSessionIndex));
    out.push_back(*k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Session read_session(const std::string& dir, int index, bool require_labels) {
  const std::string rgb_path = session_file(dir, "rgb_frames", index);
  const std::string depth_path = session_file(dir, "depth_frames", index);
  const std::string label_path = session_file(dir, "grasp_targets", index);

  const npy::Array rgb = npy::read_checked(rgb_path, npy::DType::kUint8, {0, 0, 0, 3});
  const std::size_t n = rgb.shape[0], h = rgb.shape[1], w = rgb.shape[2];
  if (n == 0) throw InputError(rgb_path + ": session is empty (0 frames)");
  if (h == 0 || w == 0)
    throw InputError(rgb_path + ": frames have zero size " + npy::shape_string(rgb.shape));
  const npy::Array depth = npy::read_checked(depth_path, npy::DType::kUint16, {n, h, w});

  Session s;
  s.index = index;
  s.frames.reserve(n);
  const std::size_t rgb_stride = h * w * 3, depth_stride = h * w;
  for (std::size_t i = 0; i < n; ++i) {
    RgbdFrame f;
    f.color_bgr = cv::Mat(static_cast<int>(h), static_cast<int>(w), CV_8UC3);
    std::memcpy(f.color_bgr.data, rgb.data<std::uint8_t>() + i * rgb_stride, rgb_stride);
    cv::Mat mm(static_cast<int>(h), static_cast<int>(w), CV_16UC1);
    std::memcpy(mm.data, depth.data<std::uint16_t>() + i * depth_stride, depth_stride * 2);
    f.depth_m = depth_mm_to_m(mm);
    f.stamp_s = static_cast<double>(i);
    s.frames.push_back(std::move(f));
  }

  if (!fs::exists(label_path)) {
    if (require_labels) throw InputError(label_path + ": label file not found");
    return s;
  }
  const npy::Array labels = npy::read_checked(label_path, npy::DType::kFloat64, {n, 3});
  const double* L = labels.data<double>();
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(L[3 * i + j]))
        throw InputError(label_path + ": label " + std::to_string(i) + " column " +
                         std::to_string(j) + " is not finite");
    }
    s.labels.push_back({L[3 * i], L[3 * i + 1], L[3 * i + 2]});
  }
  return s;
}

std::vector<Session> read_sessions(const std::string& dir, const std::vector<int>& indices,
                                   bool require_labels) {
  std::vector<int> ks = indices.empty() ? list_sessions(dir) : indices;
  if (ks.empty()) throw InputError(dir + ": no sessions (no rgb_frames_K.npy files)");
  std::vector<Session> out;
  for (int k : ks) out.push_back(read_session(dir, k, require_labels));
  return out;
}

void write_session(const std::string& dir, const Session& s) {
  if (s.frames.empty())
    throw InputError(dir + ": refusing to write an empty session " + std::to_string(s.index));
  if (!s.labels.empty() && s.labels.size() != s.frames.size())
    throw InputError(dir + ": session " + std::to_string(s.index) + " has " +
                     std::to_string(s.frames.size()) + " frames but " +
                     std::to_string(s.labels.size()) + " labels");
  fs::create_directories(dir);
  const int h = s.frames[0].color_bgr.rows, w = s.frames[0].color_bgr.cols;
  const std::size_t n = s.frames.size();
  npy::Array rgb{npy::DType::kUint8, {n, std::size_t(h), std::size_t(w), 3}, {}};
  npy::Array depth{npy::DType::kUint16, {n, std::size_t(h), std::size_t(w)}, {}};
  rgb.bytes.resize(n * h * w * 3);
  depth.bytes.resize(n * h * w * 2);
  for (std::size_t i = 0; i < n; ++i) {
    const RgbdFrame& f = s.frames[i];
    validate_frame(f, dir + " session " + std::to_string(s.index) + " frame " + std::to_string(i));
    if (f.color_bgr.rows != h || f.color_bgr.cols != w)
      throw InputError(dir + ": frame " + std::to_string(i) + " differs in size from frame 0");
    cv::Mat c = f.color_bgr.isContinuous() ? f.color_bgr : f.color_bgr.clone();
    std::memcpy(rgb.bytes.data() + i * h * w * 3, c.data, std::size_t(h) * w * 3);
    cv::Mat mm = f.has_depth() ? depth_m_to_mm(f.depth_m) : cv::Mat::zeros(h, w, CV_16UC1);
    std::memcpy(depth.bytes.data() + i * h * w * 2, mm.data, std::size_t(h) * w * 2);
  }
  npy::write(session_file(dir, "rgb_frames", s.index), rgb);
  npy::write(session_file(dir, "depth_frames", s.index), depth);
  if (!s.labels.empty()) {
    npy::Array lab{npy::DType::kFloat64, {n, 3}, std::vector<std::uint8_t>(n * 3 * 8)};
    double* L = lab.data<double>();
    for (std::size_t i = 0; i < n; ++i) {
      L[3 * i] = s.labels[i].u_px;
      L[3 * i + 1] = s.labels[i].v_px;
      L[3 * i + 2] = s.labels[i].theta_deg;
    }
    npy::write(session_file(dir, "grasp_targets", s.index), lab);
  }
}

std::vector<int> parse_index_list(const std::string& text) {
  std::vector<int> out;
  static const std::regex item_re(R"(\s*(\d+)\s*(?:-\s*(\d+))?\s*)");
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::smatch m;
    if (!std::regex_match(item, m, item_re))
      throw InputError("bad index list '" + text + "': expected e.g. 0-6 or 7,8");
    const auto a = session_index(m[1].str());
    const auto b = m[2].matched ? session_index(m[2].str()) : a;
    if (!a || !b)
      throw InputError("bad index list '" + text + "': indices are at most " +
                       std::to_string(kMaxSessionIndex));
    if (*b < *a) throw InputError("bad index range '" + item + "' in '" + text + "'");
    for (int k = *a; k <= *b; ++k) out.push_back(k);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace clearbag

// Shared by the fuzz targets: the input as a file (the readers take paths, as in the product), and
// the check that aborts on a violated invariant (libFuzzer then saves the input as a crash).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace clearbag::fuzz {

/// Aborts with a message when `cond` is false: a reader accepted something that breaks the type's
/// invariants, or a save -> load round trip changed what was loaded.
#define FUZZ_CHECK(cond)                                                                        \
  do {                                                                                          \
    if (!(cond)) {                                                                              \
      std::fprintf(stderr, "fuzz invariant violated: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                             \
    }                                                                                           \
  } while (0)

/// A scratch folder of this process (under TMPDIR, else /dev/shm when present: files in memory
/// double the executions per second; else /tmp), made once.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const char* base = tmp && *tmp                                 ? tmp
                       : std::filesystem::is_directory("/dev/shm") ? "/dev/shm"
                                                                   : "/tmp";
    std::filesystem::path d =
        std::filesystem::path(base) / ("clearbag_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes bytes to scratch_dir()/name and returns the path.
inline std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  FUZZ_CHECK(out.good());
  return path;
}
inline std::string write_file(const std::string& name, const std::string& bytes) {
  return write_file(name, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Splits an input into parts: [u32 LE length][bytes] per part but the last, which takes the rest.
/// Parts past the end are empty. The seed writer (make_corpus.cpp) builds inputs with pack().
template <std::size_t N>
std::array<std::string, N> unpack(const std::uint8_t* data, std::size_t size) {
  std::array<std::string, N> parts;
  std::size_t pos = 0;
  for (std::size_t k = 0; k + 1 < N; ++k) {
    if (size - pos < 4) return parts;
    std::uint32_t n = 0;
    for (int b = 0; b < 4; ++b) n |= std::uint32_t(data[pos + b]) << (8 * b);
    pos += 4;
    n = static_cast<std::uint32_t>(std::min<std::size_t>(n, size - pos));
    parts[k].assign(reinterpret_cast<const char*>(data + pos), n);
    pos += n;
  }
  parts[N - 1].assign(reinterpret_cast<const char*>(data + pos), size - pos);
  return parts;
}

template <std::size_t N>
std::string pack(const std::array<std::string, N>& parts) {
  std::string out;
  for (std::size_t k = 0; k + 1 < N; ++k) {
    const auto n = static_cast<std::uint32_t>(parts[k].size());
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((n >> (8 * b)) & 0xff));
    out += parts[k];
  }
  return out + parts[N - 1];
}

}  // namespace clearbag::fuzz

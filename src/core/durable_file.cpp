#include "clearbag/core/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"

namespace clearbag {

namespace fs = std::filesystem;

namespace {

/// write() until all of `bytes` is out (a regular file may take a large write in pieces).
bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "host";
  return buf;
}

/// Makes the rename itself durable (the folder's entry), best effort: not every filesystem
/// lets a folder be opened for fsync.
void sync_folder(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes) {
  std::ostringstream name;
  name << path << ".tmp." << host_name() << "." << ::getpid() << "."
       << std::hash<std::thread::id>{}(std::this_thread::get_id());
  const std::string tmp = name.str();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  if (kill_point(("write:" + fs::path(path).filename().string()).c_str())) {
    write_all(fd, bytes.data(), bytes.size() / 2);
    kill_self();
  }
  const bool ok = write_all(fd, bytes.data(), bytes.size()) && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw InputError(path + ": writing failed (" + std::strerror(saved) + "; disk full?)");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot rename the written file into place (" + ec.message() + ")");
  }
  sync_folder(fs::path(path).parent_path());
}

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": reading failed");
  return ss.str();
}

LineAppender::LineAppender(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(path + ": cannot open for appending (" + std::strerror(errno) + ")");
}

LineAppender::~LineAppender() {
  if (fd_ >= 0) ::close(fd_);
}

void LineAppender::append(std::string_view line) {
  std::string buf;
  buf.reserve(line.size() + 1);
  buf.append(line);
  buf.push_back('\n');
  if (kill_point("append")) {
    write_all(fd_, buf.data(), buf.size() / 2);
    kill_self();
  }
  if (!write_all(fd_, buf.data(), buf.size()) || ::fdatasync(fd_) != 0)
    throw InputError(path_ + ": appending failed (" + std::strerror(errno) + "; disk full?)");
}

namespace {
constexpr std::size_t kTrailerBytes = 16;
void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint64_t get_u64(std::string_view s) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | static_cast<unsigned char>(s[static_cast<std::size_t>(i)]);
  return v;
}
}  // namespace

std::string seal_with_checksum(std::string payload) {
  const std::uint64_t h = fnv1a(payload);
  const std::uint64_t n = payload.size();
  put_u64(payload, h);
  put_u64(payload, n);
  return payload;
}

std::string_view open_sealed(std::string_view sealed, const std::string& what) {
  if (sealed.size() < kTrailerBytes)
    throw InputError(what + ": too short for its checksum (" + std::to_string(sealed.size()) +
                     " bytes; torn?)");
  const std::size_t n = sealed.size() - kTrailerBytes;
  const std::string_view payload = sealed.substr(0, n);
  if (get_u64(sealed.substr(n + 8, 8)) != n)
    throw InputError(what + ": its length field disagrees with its size (torn or damaged)");
  if (get_u64(sealed.substr(n, 8)) != fnv1a(payload))
    throw InputError(what + ": checksum mismatch (damaged)");
  return payload;
}

bool kill_point(const char* name) {
  // Parsed once; the counter is per process, so "append@3" kills on the third record.
  struct Armed {
    std::string name;
    long at = 1;
    std::atomic<long> hits{0};
  };
  static Armed* armed = []() -> Armed* {
    const char* env = std::getenv("CLEARBAG_KILL_AT");
    if (!env || !*env) return nullptr;
    auto* a = new Armed;
    const std::string s = env;
    const auto at = s.find('@');
    a->name = s.substr(0, at);
    if (at != std::string::npos) a->at = std::max(1L, std::atol(s.c_str() + at + 1));
    return a;
  }();
  if (!armed) return false;
  const std::string& want = armed->name;
  const bool prefix = !want.empty() && want.back() == '*';
  if (prefix ? std::string_view(name).substr(0, want.size() - 1) !=
                   std::string_view(want).substr(0, want.size() - 1)
             : want != name)
    return false;
  return armed->hits.fetch_add(1) + 1 == armed->at;
}

void kill_self() {
  std::raise(SIGKILL);
  std::abort();  // not reached
}

}  // namespace clearbag

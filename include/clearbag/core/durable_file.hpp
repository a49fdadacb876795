#pragma once
/// Files that survive the process being killed at any instant (SIGKILL, a cluster's preemption):
/// whole-file writes that readers see entirely or not at all, an append-only log whose records are
/// each one write() and one fsync, checksummed blobs, and named kill points for the tests that
/// prove it (docs/cluster.md, "Kill and resume").
#include <cstdint>
#include <string>
#include <string_view>

namespace clearbag {

/// Writes `bytes` to a temporary file beside `path` (its name carries host, pid and thread, so
/// that processes sharing a folder over a network filesystem never share one), fsyncs it and
/// renames it over `path`. A reader sees the old file or the new one, never a part. Throws
/// InputError naming the file on failure (the temporary file is removed). Kill point
/// "write:<file name>" (see kill_point) dies with half of the temporary file written.
void write_file_atomically(const std::string& path, std::string_view bytes);

/// Reads a whole file; throws InputError naming it when it cannot be read.
std::string read_whole_file(const std::string& path);

/// An append-only file of lines: each append is one write() of the whole line followed by
/// fdatasync, so a line that append() returned from survives a kill, and a kill leaves at most
/// one torn last line (without its '\n'), which readers discard (sweep.hpp, read_trials).
class LineAppender {
 public:
  /// Opens (creates) `path` for appending; throws InputError naming it.
  explicit LineAppender(const std::string& path);
  ~LineAppender();
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;
  /// Appends `line` + '\n' durably. Kill point "append" dies with half of the line written.
  void append(std::string_view line);

 private:
  std::string path_;
  int fd_ = -1;
};

/// `payload` followed by a 16-byte trailer: the FNV-1a 64 of the payload and its length.
std::string seal_with_checksum(std::string payload);
/// The payload of a sealed blob; throws InputError("<what>: ...") when it is too short, its
/// length disagrees or its checksum does not match (a torn or damaged file).
std::string_view open_sealed(std::string_view sealed, const std::string& what);

/// Test hook. The environment variable CLEARBAG_KILL_AT=NAME[@K] makes the K-th (default 1st)
/// call of kill_point(NAME) in this process return true, after which the caller leaves its
/// write half done and calls kill_self(). A NAME ending in '*' matches every point it begins
/// (write:bag_* is any settled state's file). Points: "append" (a record line), "trial" (a
/// finished trial before its record), "write:<file name>", "dataset_sample" (a data-set sample
/// between its npy files and its labels file). With the variable unset this costs one branch.
bool kill_point(const char* name);
/// raise(SIGKILL): the process ends at once, as when a scheduler kills it.
[[noreturn]] void kill_self();

}  // namespace clearbag

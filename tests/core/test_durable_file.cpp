// Durable files: a checksummed blob refuses every truncation and a flipped bit, an atomic write
// leaves the whole file and no temporary, appended lines end in '\n' each.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "clearbag/core/durable_file.hpp"
#include "common/test_util.hpp"

namespace fs = std::filesystem;
using namespace clearbag;

TEST(SealedBlob, RoundTripsAndRefusesEveryTruncationAndAnyFlippedBit) {
  const std::string payload = "settled state \x01\x02\x03 bytes";
  const std::string sealed = seal_with_checksum(payload);
  EXPECT_EQ(open_sealed(sealed, "t"), payload);
  EXPECT_EQ(open_sealed(seal_with_checksum(""), "t"), "");
  for (std::size_t n = 0; n < sealed.size(); ++n)
    EXPECT_THROW(open_sealed(std::string_view(sealed).substr(0, n), "t"), InputError)
        << n << " bytes";
  for (std::size_t i = 0; i < sealed.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = sealed;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      EXPECT_THROW(open_sealed(bad, "t"), InputError) << "byte " << i << " bit " << bit;
    }
  EXPECT_NE(test::input_error([&] {
              open_sealed(sealed.substr(0, 3), "cache/x.state");
            }).find("cache/x.state"),
            std::string::npos);
}

TEST(AtomicWrite, ReplacesTheFileWholeAndLeavesNoTemporaryFile) {
  const auto dir = test::temp_dir("atomic_write");
  const std::string path = (dir / "summary.json").string();
  write_file_atomically(path, "old\n");
  write_file_atomically(path, "new contents\n");
  EXPECT_EQ(read_whole_file(path), "new contents\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) ++files, (void)e;
  EXPECT_EQ(files, 1);
  EXPECT_THROW(write_file_atomically((dir / "no" / "such" / "folder").string(), "x"), InputError);
  EXPECT_THROW(read_whole_file((dir / "absent").string()), InputError);
  fs::remove_all(dir);
}

TEST(LineAppender, EachAppendIsOneWholeLineAfterTheExistingOnes) {
  const auto dir = test::temp_dir("appender");
  const std::string path = (dir / "trials.jsonl").string();
  std::ofstream(path) << "{\"a\":1}\n";
  {
    LineAppender out(path);
    out.append("{\"b\":2}");
    out.append("{\"c\":3}");
  }
  EXPECT_EQ(read_whole_file(path), "{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n");
  EXPECT_THROW(LineAppender((dir / "no" / "x").string()), InputError);
  fs::remove_all(dir);
}

TEST(KillPoint, IsNeverArmedWithoutTheEnvironmentVariable) {
  // The test binary runs without CLEARBAG_KILL_AT (the kills themselves:
  // tests/cli/test_kill_resume.cpp).
  ASSERT_EQ(std::getenv("CLEARBAG_KILL_AT"), nullptr);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(kill_point("append"));
}

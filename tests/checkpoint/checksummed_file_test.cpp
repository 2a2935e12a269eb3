// Checksummed files: round trip, and every kind of damage refused with a clear message.
#include "common/checkpoint/checksummed_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "temp_dir.hpp"

namespace srmt::checkpoint {
namespace {

namespace fs = std::filesystem;

std::string ErrorReading(const fs::path& path) {
  try {
    ReadChecksummedFile(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no CheckpointError for " << path;
  return "";
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ChecksummedFile, RoundTrips) {
  TempDir dir;
  const std::string payload("scheduler\0normaliser\xff", 21);
  WriteChecksummedFile(dir / "a.bin", payload);
  EXPECT_EQ(ReadChecksummedFile(dir / "a.bin"), payload);
  EXPECT_EQ(fs::file_size(dir / "a.bin"), kChecksummedHeaderSize + payload.size());
  WriteChecksummedFile(dir / "empty.bin", "");
  EXPECT_EQ(ReadChecksummedFile(dir / "empty.bin"), "");
}

TEST(ChecksummedFile, RefusesTruncation) {
  TempDir dir;
  const fs::path path = dir / "a.bin";
  WriteChecksummedFile(path, std::string(100, 'p'));
  const std::string good = ReadFile(path);
  for (size_t keep : {size_t(0), size_t(10), kChecksummedHeaderSize, size_t(70), good.size() - 1}) {
    WritePlain(path, good.substr(0, keep));
    const std::string error = ErrorReading(path);
    EXPECT_TRUE(Contains(error, "truncated")) << keep << ": " << error;
    EXPECT_TRUE(Contains(error, path.string())) << error;
  }
}

TEST(ChecksummedFile, RefusesCorruption) {
  TempDir dir;
  const fs::path path = dir / "a.bin";
  WriteChecksummedFile(path, std::string(100, 'p'));
  const std::string good = ReadFile(path);

  std::string bad = good;
  bad[kChecksummedHeaderSize + 50] ^= 0x20;  // payload
  WritePlain(path, bad);
  EXPECT_TRUE(Contains(ErrorReading(path), "checksum mismatch: stored crc32c"));

  bad = good;
  bad[8] ^= 0x01;  // the size field
  WritePlain(path, bad);
  EXPECT_TRUE(Contains(ErrorReading(path), "header checksum mismatch"));

  bad = good;
  bad[0] = 'X';
  WritePlain(path, bad);
  EXPECT_TRUE(Contains(ErrorReading(path), "bad magic"));

  WritePlain(path, good + "extra");
  EXPECT_TRUE(Contains(ErrorReading(path), "trailing data"));

  EXPECT_TRUE(Contains(ErrorReading(dir / "missing.bin"), "cannot open"));
}

}  // namespace
}  // namespace srmt::checkpoint

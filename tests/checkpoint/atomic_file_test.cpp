// Atomic writes: complete files appear, failed writes leave nothing (or the old file) behind.
#include "common/checkpoint/atomic_file.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/crc32c.hpp"
#include "temp_dir.hpp"

namespace srmt::checkpoint {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReplaces) {
  TempDir dir;
  const fs::path path = dir / "state.bin";
  WriteFileAtomic(path, std::string("first\0version", 13));
  EXPECT_EQ(ReadFile(path), std::string("first\0version", 13));
  WriteFileAtomic(path, "second");
  EXPECT_EQ(ReadFile(path), "second");
  EXPECT_EQ(dir.Count(), 1);  // no temp file left
}

TEST(AtomicFile, NothingVisibleBeforeCommit) {
  TempDir dir;
  const fs::path path = dir / "weights.safetensors";
  AtomicFileWriter writer(path);
  writer.Write("abc");
  writer.Write("def");
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::exists(writer.temp_path()));
  EXPECT_EQ(writer.temp_path().parent_path(), path.parent_path());  // same file system
  EXPECT_EQ(writer.bytes_written(), 6u);
  EXPECT_EQ(writer.crc32c(), Crc32c("abcdef", 6));
  writer.Commit();
  EXPECT_EQ(ReadFile(path), "abcdef");
  EXPECT_FALSE(fs::exists(writer.temp_path()));
  EXPECT_THROW(writer.Write("x"), CheckpointError);
}

TEST(AtomicFile, FailingWriterLeavesNoPartialFile) {
  TempDir dir;
  const fs::path path = dir / "checkpoint.bin";
  EXPECT_THROW(WriteFileAtomic(path,
                               [](AtomicFileWriter& w) {
                                 w.Write(std::string(4096, 'x'));
                                 throw std::runtime_error("disk on fire");
                               }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(dir.Count(), 0);
}

TEST(AtomicFile, FailingWriterKeepsTheOldFile) {
  TempDir dir;
  const fs::path path = dir / "checkpoint.bin";
  WriteFileAtomic(path, "old complete checkpoint");
  EXPECT_THROW(WriteFileAtomic(path,
                               [](AtomicFileWriter& w) {
                                 w.Write("new but part");
                                 throw std::runtime_error("killed");
                               }),
               std::runtime_error);
  EXPECT_EQ(ReadFile(path), "old complete checkpoint");
  EXPECT_EQ(dir.Count(), 1);
}

TEST(AtomicFile, ErrorsNameTheFile) {
  TempDir dir;
  const fs::path path = dir / "no_such_dir" / "x.bin";
  try {
    WriteFileAtomic(path, "x");
    FAIL() << "expected CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_dir"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot create temp file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadFile(dir / "missing.bin"), CheckpointError);
}

}  // namespace
}  // namespace srmt::checkpoint

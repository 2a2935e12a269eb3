// Atomic file replacement: temp file in the same folder, fsync, rename, fsync the folder.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace srmt::checkpoint {

// Writes a file so that readers see either the old file or the complete new one, even
// across a crash: the bytes go to a hidden temp file beside the target
// (".<name>.tmp-<pid>-<n>"), which Commit() fsyncs, renames over the target and makes
// durable by fsyncing the folder. Destroying the writer without Commit() (an exception, a
// failed write) removes the temp file and leaves the target untouched. Every failure throws
// CheckpointError naming the file and the system error.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Write(const void* data, size_t n);
  void Write(std::string_view bytes) { Write(bytes.data(), bytes.size()); }
  size_t bytes_written() const { return bytes_written_; }
  // The CRC-32C of everything written so far.
  uint32_t crc32c() const { return crc32c_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }

  void Commit();

 private:
  void Abort() noexcept;

  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  int fd_ = -1;
  bool committed_ = false;
  size_t bytes_written_ = 0;
  uint32_t crc32c_ = 0;
};

// Calls write(writer) and commits; if write throws, nothing is visible and the exception
// propagates.
void WriteFileAtomic(const std::filesystem::path& path,
                     const std::function<void(AtomicFileWriter&)>& write);
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// The whole file; throws CheckpointError if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace srmt::checkpoint

// Atomic file replacement: temp file in the same folder, fsync, rename, fsync the folder.
#include "common/checkpoint/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/crc32c.hpp"
#include "common/util/regular_file.hpp"

namespace srmt::checkpoint {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void FailErrno(const fs::path& path, const char* what, int err) {
  throw CheckpointError(fmt::format("{}: {}: {}", path.string(), what, std::strerror(err)));
}

fs::path TempPathFor(const fs::path& path) {
  static std::atomic<uint64_t> counter{0};
  return path.parent_path() / fmt::format(".{}.tmp-{}-{}", path.filename().string(),
                                          static_cast<long>(::getpid()), counter++);
}

void FsyncDir(const fs::path& dir) {
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) FailErrno(d, "cannot open folder to fsync", errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    FailErrno(d, "fsync of folder failed", err);
  }
  ::close(fd);
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(fs::path path)
    : path_(std::move(path)), temp_path_(TempPathFor(path_)) {
  if (path_.filename().empty()) {
    throw CheckpointError(fmt::format("{}: not a file name", path_.string()));
  }
  fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) FailErrno(temp_path_, "cannot create temp file", errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) Abort();
}

void AtomicFileWriter::Abort() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  ::unlink(temp_path_.c_str());
}

void AtomicFileWriter::Write(const void* data, size_t n) {
  if (fd_ < 0) throw CheckpointError(fmt::format("{}: write after commit", path_.string()));
  const auto* p = static_cast<const char*>(data);
  size_t left = n;
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      FailErrno(temp_path_, "write failed", errno);
    }
    p += w;
    left -= static_cast<size_t>(w);
  }
  crc32c_ = Crc32c(data, n, crc32c_);
  bytes_written_ += n;
}

void AtomicFileWriter::Commit() {
  if (fd_ < 0) throw CheckpointError(fmt::format("{}: committed twice", path_.string()));
  if (::fsync(fd_) != 0) FailErrno(temp_path_, "fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) FailErrno(temp_path_, "close failed", errno);
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    FailErrno(path_, "rename of the temp file failed", errno);
  }
  committed_ = true;
  FsyncDir(path_.parent_path());
}

void WriteFileAtomic(const fs::path& path, const std::function<void(AtomicFileWriter&)>& write) {
  AtomicFileWriter writer(path);
  write(writer);
  writer.Commit();
}

void WriteFileAtomic(const fs::path& path, std::string_view content) {
  WriteFileAtomic(path, [content](AtomicFileWriter& w) { w.Write(content); });
}

std::string ReadFile(const fs::path& path) {
  if (const std::string why = util::NotAReadableFile(path, "file"); !why.empty()) {
    throw CheckpointError(why);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) FailErrno(path, "cannot open", errno);
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) throw CheckpointError(fmt::format("{}: read failed", path.string()));
  return out.str();
}

}  // namespace srmt::checkpoint

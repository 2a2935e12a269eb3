// RunFolderLock: flock(LOCK_EX | LOCK_NB), the holder's pid written into the file.
#include "common/checkpoint/run_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "common/checkpoint/checkpoint_error.hpp"

namespace srmt::checkpoint {

RunFolderLock::RunFolderLock(const std::filesystem::path& run_dir) {
  std::error_code ec;
  std::filesystem::create_directories(run_dir, ec);
  const std::filesystem::path path = run_dir / ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw CheckpointError(fmt::format("{}: cannot open the run folder's lock: {}", path.string(),
                                      std::strerror(errno)));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof(buf) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      std::string holder = n > 0 ? std::string(buf, size_t(n)) : "";
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      throw CheckpointError(fmt::format(
          "run folder {} is in use by another trainer{}: one trainer per run folder (wait for "
          "it, stop it, or give another --run-dir)",
          run_dir.string(), holder.empty() ? "" : fmt::format(" (pid {})", holder)));
    }
    throw CheckpointError(fmt::format("{}: cannot lock: {}", path.string(), std::strerror(err)));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }
}

RunFolderLock::~RunFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace srmt::checkpoint

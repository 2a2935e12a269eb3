// One trainer per run folder: an exclusive flock on <run_dir>/.lock, held while the trainer
// runs and released by the kernel when it exits, however it exits (no stale locks).
#pragma once

#include <filesystem>

namespace srmt::checkpoint {

class RunFolderLock {
 public:
  // Creates the folder if needed and takes the lock; throws CheckpointError naming the folder
  // and the holder's pid when another process (or another lock in this one) holds it.
  explicit RunFolderLock(const std::filesystem::path& run_dir);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace srmt::checkpoint

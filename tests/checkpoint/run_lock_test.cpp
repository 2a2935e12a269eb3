// One trainer per run folder: a second lock on a held folder is refused, naming the folder and
// the holder's pid; the lock is free again once its holder is gone.
#include "common/checkpoint/run_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <optional>
#include <string>

#include "common/checkpoint/checkpoint_error.hpp"
#include "temp_dir.hpp"

namespace srmt::checkpoint {
namespace {

TEST(RunFolderLock, SecondHolderIsRefusedUntilTheFirstIsGone) {
  TempDir dir;
  const auto run = dir.path() / "run";
  std::optional<RunFolderLock> first;
  first.emplace(run);
  try {
    RunFolderLock second(run);
    ADD_FAILURE() << "a second lock on a held run folder";
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("is in use by another trainer"), std::string::npos) << m;
    EXPECT_NE(m.find(run.string()), std::string::npos) << m;
    EXPECT_NE(m.find("pid " + std::to_string(::getpid())), std::string::npos) << m;
  }
  first.reset();
  EXPECT_NO_THROW(RunFolderLock again(run));
}

}  // namespace
}  // namespace srmt::checkpoint

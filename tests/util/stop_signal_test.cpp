// The stop signals, in a child process of their own: the first SIGINT or SIGTERM sets the flag
// and the program goes on; the same stop said again at once (Ctrl-C to the process group, then
// a launcher's forward) is not a kill; a repeat after the grace kills with that signal.
#include "common/util/stop_signal.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

namespace srmt::util {
namespace {

TEST(StopSignals, FirstStopsARepeatAtOnceIsTheSameStopALaterOneKills) {
  int to_parent[2];
  ASSERT_EQ(pipe(to_parent), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::atomic<bool>& stop = InstallStopSignals();
    raise(SIGINT);
    raise(SIGTERM);  // within the grace: the same stop
    const char ok = stop.load() ? 'y' : 'n';
    if (write(to_parent[1], &ok, 1) != 1) _exit(3);
    std::this_thread::sleep_for(std::chrono::nanoseconds(kRepeatGraceNs) +
                                std::chrono::milliseconds(100));
    raise(SIGTERM);  // after the grace: kills
    _exit(0);        // not reached
  }
  char got = 0;
  ASSERT_EQ(read(to_parent[0], &got, 1), 1);
  EXPECT_EQ(got, 'y') << "the flag was not set, or the repeat killed the process";
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the repeat after the grace did not kill";
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  close(to_parent[0]);
  close(to_parent[1]);
}

}  // namespace
}  // namespace srmt::util

// The stop-signal flag.
#include "common/util/stop_signal.hpp"

#include <time.h>

#include <csignal>

namespace srmt::util {
namespace {

std::atomic<bool> g_stop{false};
// When the first signal came (CLOCK_MONOTONIC nanoseconds; 0: none yet).
std::atomic<long long> g_first_ns{0};

long long NowNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

void OnSignal(int sig) {
  const long long now = NowNs();
  long long expected = 0;
  if (g_first_ns.compare_exchange_strong(expected, now)) {
    g_stop.store(true);
    return;
  }
  // A repeat within the grace is the same stop said twice (Ctrl-C reaches the whole process
  // group, then a launcher forwards it); a later one kills at once.
  if (now - expected < kRepeatGraceNs) return;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::atomic<bool>& InstallStopSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return g_stop;
}

}  // namespace srmt::util

// The stop-signal flag.
#include "common/util/stop_signal.hpp"

#include <csignal>

namespace srmt::util {
namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int sig) {
  g_stop.store(true);
  std::signal(sig, SIG_DFL);
}

}  // namespace

std::atomic<bool>& InstallStopSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return g_stop;
}

}  // namespace srmt::util

// SIGINT and SIGTERM as a stop flag: the first sets it (the program ends as at a budget,
// writing what it has); a repeat within kRepeatGraceNs is the same stop said twice (a terminal's
// Ctrl-C reaches the whole process group and a launcher such as deploy/launch-local.sh forwards
// it); one after that kills at once.
#pragma once

#include <atomic>

namespace srmt::util {

inline constexpr long long kRepeatGraceNs = 2'000'000'000LL;  // 2 s

// Installs the handlers and returns the flag they set.
std::atomic<bool>& InstallStopSignals();

}  // namespace srmt::util

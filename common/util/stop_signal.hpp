// SIGINT and SIGTERM as a stop flag: the first sets it (the program ends as at a budget,
// writing what it has), a second one kills at once.
#pragma once

#include <atomic>

namespace srmt::util {

// Installs the handlers and returns the flag they set.
std::atomic<bool>& InstallStopSignals();

}  // namespace srmt::util

// Inputs that must be files: a FIFO would block open() (and with it SIGTERM's handling), a
// device such as /dev/zero would be read until memory runs out, a folder reads as nothing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace srmt::util {

// Why `path` cannot be read as a `what` ("config file", "map file", ...): "" when it is a
// regular file (symbolic links followed) of at most `max_bytes`, else a message naming the
// path and the problem (missing, a FIFO, a device, a folder, too large). stat() only: nothing
// is opened, so a FIFO does not block.
std::string NotAReadableFile(const std::filesystem::path& path, const std::string& what,
                             uint64_t max_bytes = UINT64_MAX);

}  // namespace srmt::util

#include "common/util/regular_file.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace srmt::util {

std::string NotAReadableFile(const std::filesystem::path& path, const std::string& what,
                             uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return fmt::format("cannot open {} '{}': {}", what, path.string(), std::strerror(errno));
  }
  const char* kind = S_ISDIR(st.st_mode)    ? "a folder"
                     : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : nullptr;
  if (kind != nullptr) {
    return fmt::format("{} '{}' is {}, not a regular file", what, path.string(), kind);
  }
  if (!S_ISREG(st.st_mode)) {
    return fmt::format("{} '{}' is not a regular file", what, path.string());
  }
  if (uint64_t(st.st_size) > max_bytes) {
    return fmt::format("{} '{}' has {} bytes, more than the {} a {} may have", what, path.string(),
                       st.st_size, max_bytes, what);
  }
  return "";
}

}  // namespace srmt::util

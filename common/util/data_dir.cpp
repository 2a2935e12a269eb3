// The data folder.
#include "common/util/data_dir.hpp"

#include <cstdlib>

namespace srmt::util {

std::filesystem::path DataDir() {
  if (const char* d = std::getenv("SRMT_DATA_DIR"); d && *d) return d;
#ifdef SRMT_DEFAULT_DATA_DIR
  return SRMT_DEFAULT_DATA_DIR;
#else
  return "data";
#endif
}

std::filesystem::path ResolveDataPath(const std::filesystem::path& path) {
  if (path.is_absolute() || std::filesystem::exists(path)) return path;
  return DataDir() / path;
}

}  // namespace srmt::util

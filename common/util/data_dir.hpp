// Where the benchmark data lives: $SRMT_DATA_DIR when set, else the repository's data/ folder
// as the build recorded it (SRMT_DEFAULT_DATA_DIR), else "data".
#pragma once

#include <filesystem>

namespace srmt::util {

std::filesystem::path DataDir();

// `path` as given when it exists or is absolute; otherwise resolved against DataDir() (so
// "pogema-benchmark/01-random-lmapf.yaml" works from any working directory).
std::filesystem::path ResolveDataPath(const std::filesystem::path& path);

}  // namespace srmt::util

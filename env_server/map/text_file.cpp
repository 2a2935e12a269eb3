// Whole-file reads for the map parsers.
#include "env_server/map/text_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/util/regular_file.hpp"

namespace srmt::env {

std::string ReadTextFile(const std::filesystem::path& path) {
  // Maps, map lists, scenarios: regular files of up to 1 GiB (a FIFO would block open(), a
  // device such as /dev/zero be read until memory ran out).
  if (const std::string why = util::NotAReadableFile(path, "input file", uint64_t(1) << 30);
      !why.empty()) {
    throw std::invalid_argument(why);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument(
        fmt::format("cannot open '{}': {}", path.string(), std::strerror(errno)));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(fmt::format("cannot read '{}'", path.string()));
  return std::move(ss).str();
}

}  // namespace srmt::env

// Formats and throws check failures.
#include "common/util/check.hpp"

namespace srmt::util {

void FailCheck(const char* file, int line, const std::string& what) {
  throw CheckError(fmt::format("{}:{}: {}", file, line, what));
}

}  // namespace srmt::util

// How many times `needle` occurs in `s` (the SVG tests count elements this way).
#pragma once

#include <cstddef>
#include <string>

namespace srmt::env::testing {

inline size_t Count(const std::string& s, const std::string& needle) {
  size_t n = 0;
  for (size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}

}  // namespace srmt::env::testing

// Checked arithmetic for sizes read from files and messages: every product of counts
// that a reader allocates or compares goes through here, so none can wrap.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string_view>

namespace srmt::util {

// a * b, or std::invalid_argument naming `what` when it does not fit in 64 bits.
inline uint64_t CheckedMul(uint64_t a, uint64_t b, std::string_view what) {
  uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) {
    throw std::invalid_argument(fmt::format("{}: {} x {} does not fit in 64 bits", what, a, b));
  }
  return r;
}

// The product of non-negative extents (a shape's element count), times `scale` (bytes per
// element), or std::invalid_argument naming `what`.
inline uint64_t CheckedProduct(std::span<const int64_t> extents, uint64_t scale,
                               std::string_view what) {
  uint64_t n = scale;
  for (int64_t e : extents) {
    if (e < 0) throw std::invalid_argument(fmt::format("{}: negative extent {}", what, e));
    n = CheckedMul(n, uint64_t(e), what);
  }
  return n;
}

}  // namespace srmt::util

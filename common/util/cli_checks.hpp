// CLI11 checks the commands share, so every budget, count and file flag refuses the same bad
// values with the same words (a 0, negative or NaN budget is not "no budget").
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace srmt::util {

namespace detail {
inline std::string FiniteAtLeast(const std::string& s, bool allow_zero) {
  double x = 0.0;
  try {
    size_t used = 0;
    x = std::stod(s, &used);
    if (used != s.size()) return "expected a number, got '" + s + "'";
  } catch (const std::exception&) {
    return "expected a number, got '" + s + "'";
  }
  if (!std::isfinite(x) || x < 0 || (x == 0 && !allow_zero)) {
    return std::string(allow_zero ? "must be a finite number >= 0"
                                  : "must be a finite number > 0") +
           ", got " + s;
  }
  return "";
}
}  // namespace detail

// A number > 0 and finite (a time budget: 0, negative or NaN is not "no budget").
inline const CLI::Validator kPositiveFinite(
    [](std::string& s) { return detail::FiniteAtLeast(s, false); }, "POSITIVE");
// A number >= 0 and finite (where 0 means "none", as the flag's help says).
inline const CLI::Validator kNonNegativeFinite(
    [](std::string& s) { return detail::FiniteAtLeast(s, true); }, "NON-NEGATIVE");

// A count in [1, hi].
inline CLI::Validator CountUpTo(long long hi) { return CLI::Range(1LL, hi); }

}  // namespace srmt::util

// Always-on checks that throw with file, line and both values (open_spiel style).
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace srmt::util {

// Thrown by every SRMT_CHECK_* failure; carries a message naming the failed condition.
class CheckError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void FailCheck(const char* file, int line, const std::string& what);

}  // namespace srmt::util

#define SRMT_CHECK(cond, ...)                                                    \
  do {                                                                           \
    if (!(cond)) [[unlikely]] {                                                  \
      ::srmt::util::FailCheck(__FILE__, __LINE__,                                \
                              std::string("check failed: " #cond)                \
                                  __VA_OPT__(+": " + fmt::format(__VA_ARGS__))); \
    }                                                                            \
  } while (false)

#define SRMT_CHECK_OP_(a, b, op)                                                            \
  do {                                                                                      \
    const auto& srmt_a_ = (a);                                                              \
    const auto& srmt_b_ = (b);                                                              \
    if (!(srmt_a_ op srmt_b_)) [[unlikely]] {                                               \
      ::srmt::util::FailCheck(                                                              \
          __FILE__, __LINE__,                                                               \
          fmt::format("check failed: " #a " " #op " " #b " ({} vs {})", srmt_a_, srmt_b_)); \
    }                                                                                       \
  } while (false)

#define SRMT_CHECK_EQ(a, b) SRMT_CHECK_OP_(a, b, ==)
#define SRMT_CHECK_NE(a, b) SRMT_CHECK_OP_(a, b, !=)
#define SRMT_CHECK_LT(a, b) SRMT_CHECK_OP_(a, b, <)
#define SRMT_CHECK_LE(a, b) SRMT_CHECK_OP_(a, b, <=)
#define SRMT_CHECK_GT(a, b) SRMT_CHECK_OP_(a, b, >)
#define SRMT_CHECK_GE(a, b) SRMT_CHECK_OP_(a, b, >=)

#ifdef NDEBUG
#define SRMT_DCHECK(cond, ...) \
  do {                         \
  } while (false)
#else
#define SRMT_DCHECK(cond, ...) SRMT_CHECK(cond __VA_OPT__(, ) __VA_ARGS__)
#endif

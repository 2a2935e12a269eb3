// Helpers shared by the map tests: fixture paths and exception-message matching.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace srmt::env::testing {

inline std::filesystem::path DataDir() { return SRMT_DATA_DIR; }
inline std::filesystem::path AssetDir() {
  return std::filesystem::path(SRMT_TEST_ASSETS) / "env_map";
}

// Expects `statement` to throw std::invalid_argument whose message contains every substring.
#define EXPECT_INVALID_ARGUMENT(statement, ...)                                  \
  do {                                                                           \
    try {                                                                        \
      statement;                                                                 \
      ADD_FAILURE() << "expected std::invalid_argument from " #statement;        \
    } catch (const std::invalid_argument& e) {                                   \
      for (const char* part : {__VA_ARGS__}) {                                   \
        EXPECT_THAT(e.what(), ::testing::HasSubstr(part)) << "from " #statement; \
      }                                                                          \
    }                                                                            \
  } while (false)

}  // namespace srmt::env::testing

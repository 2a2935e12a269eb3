// The always-on checks report the condition and both values.
#include <gtest/gtest.h>

#include "common/util/check.hpp"

namespace srmt {
namespace {

TEST(Check, PassingChecksDoNothing) {
  EXPECT_NO_THROW(SRMT_CHECK(1 + 1 == 2));
  EXPECT_NO_THROW(SRMT_CHECK_EQ(3, 3));
  EXPECT_NO_THROW(SRMT_CHECK_LT(2, 3));
}

TEST(Check, FailureNamesConditionAndValues) {
  try {
    int rows = 4;
    SRMT_CHECK_EQ(rows, 5);
    FAIL() << "no throw";
  } catch (const util::CheckError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rows == 5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(4 vs 5)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("check_test.cpp"), std::string::npos) << msg;
  }
}

TEST(Check, MessageArguments) {
  try {
    SRMT_CHECK(false, "bad key '{}'", "obs_radius");
    FAIL() << "no throw";
  } catch (const util::CheckError& e) {
    EXPECT_NE(std::string(e.what()).find("bad key 'obs_radius'"), std::string::npos);
  }
}

}  // namespace
}  // namespace srmt

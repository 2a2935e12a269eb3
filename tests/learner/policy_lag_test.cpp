// Policy-lag filter: which samples are dropped and how they are counted.
#include "learner/core/policy_lag.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace srmt::learner {
namespace {

TEST(PolicyLag, DropsLagAtOrAboveMaxPolicyLag) {
  // current 10, max lag 2: diffs 0, 1, 2, 3, -1, 5 (the last already invalid).
  std::vector<int64_t> versions = {10, 9, 8, 7, 11, 5};
  std::vector<uint8_t> valids = {1, 1, 1, 1, 1, 0};
  PolicyLagStats stats;
  const int64_t dropped = filter_policy_lag(valids.data(), versions.data(), 10, 2, 6, &stats);
  EXPECT_EQ(dropped, 2);
  EXPECT_EQ(valids, (std::vector<uint8_t>{1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(stats.num_samples, 6);
  EXPECT_EQ(stats.num_dropped, 2);
  EXPECT_EQ(stats.num_from_future, 1);
  EXPECT_EQ(stats.version_diff_min, -1);
  EXPECT_EQ(stats.version_diff_max, 5);
  EXPECT_DOUBLE_EQ(stats.version_diff_avg, 10.0 / 6.0);
}

TEST(PolicyLag, MaxPolicyLagOneKeepsOnlyCurrentWeights) {
  std::vector<int64_t> versions = {4, 3, 4};
  std::vector<uint8_t> valids = {1, 1, 1};
  EXPECT_EQ(filter_policy_lag(valids.data(), versions.data(), 4, 1, 3, nullptr), 1);
  EXPECT_EQ(valids, (std::vector<uint8_t>{1, 0, 1}));
}

TEST(PolicyLag, RejectsNonPositiveMaxLag) {
  std::vector<int64_t> versions = {0};
  std::vector<uint8_t> valids = {1};
  EXPECT_ANY_THROW(filter_policy_lag(valids.data(), versions.data(), 0, 0, 1, nullptr));
}

}  // namespace
}  // namespace srmt::learner

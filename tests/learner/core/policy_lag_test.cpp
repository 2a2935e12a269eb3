// The policy-lag rule: which samples are too stale to train on.
#include "learner/core/policy_lag.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace srmt::learner {
namespace {

std::vector<bool> Stale(int64_t current, const std::vector<int64_t>& versions, int64_t max_lag) {
  std::vector<bool> out;
  for (int64_t v : versions) out.push_back(TooStale(current, v, max_lag));
  return out;
}

TEST(PolicyLag, DropsLagAtOrAboveMaxPolicyLag) {
  // current 10, max lag 2: lags 0, 1, 2, 3, -1 (from the future: kept), 5.
  EXPECT_EQ(Stale(10, {10, 9, 8, 7, 11, 5}, 2),
            (std::vector<bool>{false, false, true, true, false, true}));
}

TEST(PolicyLag, MaxPolicyLagOneKeepsOnlyCurrentWeights) {
  EXPECT_EQ(Stale(4, {4, 3, 4}, 1), (std::vector<bool>{false, true, false}));
}

TEST(PolicyLag, RejectsNonPositiveMaxLag) { EXPECT_ANY_THROW(TooStale(0, 0, 0)); }

}  // namespace
}  // namespace srmt::learner

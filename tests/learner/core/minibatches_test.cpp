// Minibatch split: contiguous without shuffling; recurrence-aligned permutation with it.
#include "learner/core/minibatches.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace srmt::learner {
namespace {

TEST(Minibatches, ContiguousSlicesWithoutShuffling) {
  std::mt19937_64 rng(1);
  const auto mbs = make_minibatches(12, 4, 2, false, rng);
  ASSERT_EQ(mbs.size(), 3u);
  EXPECT_EQ(mbs[0], (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(mbs[2], (std::vector<int64_t>{8, 9, 10, 11}));
}

TEST(Minibatches, ShuffledIsAPermutationOfRecurrenceBlocks) {
  std::mt19937_64 rng(7);
  const int64_t recurrence = 4;
  const auto mbs = make_minibatches(64, 16, recurrence, true, rng);
  ASSERT_EQ(mbs.size(), 4u);
  std::vector<int64_t> all;
  for (const auto& mb : mbs) {
    ASSERT_EQ(mb.size(), 16u);
    for (size_t i = 0; i < mb.size(); i += recurrence) {
      EXPECT_EQ(mb[i] % recurrence, 0);  // a block starts on a block boundary
      for (int64_t j = 1; j < recurrence; ++j) EXPECT_EQ(mb[i + j], mb[i] + j);
    }
    all.insert(all.end(), mb.begin(), mb.end());
  }
  std::vector<int64_t> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  for (int64_t i = 0; i < 64; ++i) EXPECT_EQ(sorted[i], i);
  std::vector<int64_t> identity(64);
  for (int64_t i = 0; i < 64; ++i) identity[i] = i;
  EXPECT_NE(all, identity);  // shuffled
  std::mt19937_64 same(7);
  EXPECT_EQ(make_minibatches(64, 16, recurrence, true, same), mbs);  // deterministic
}

TEST(Minibatches, RejectsSizesThatDoNotDivide) {
  std::mt19937_64 rng(1);
  EXPECT_ANY_THROW(make_minibatches(10, 4, 1, false, rng));
  EXPECT_ANY_THROW(make_minibatches(12, 4, 5, true, rng));
}

}  // namespace
}  // namespace srmt::learner

// The portable PRNG against reference outputs of splitmix64 and xoshiro256** (computed with an
// independent implementation), so episodes stay identical across hosts and versions.
#include "common/util/rng.hpp"

#include <gtest/gtest.h>

#include <set>

namespace srmt::util {
namespace {

TEST(Rng, MatchesReferenceStreams) {
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64(state), 0xe220a8397b1dcdafull);
  Rng zero(0);
  EXPECT_EQ(zero.Next(), 0x99ec5f36cb75f2b4ull);
  EXPECT_EQ(zero.Next(), 0xbf6e1f784956452aull);
  EXPECT_EQ(zero.Next(), 0x1a5f849d4933e6e0ull);
  Rng r42(42);
  EXPECT_EQ(r42.Next(), 0x15780b2e0c2ec716ull);
  EXPECT_EQ(r42.Next(), 0x6104d9866d113a7eull);
  EXPECT_EQ(r42.Next(), 0xae17533239e499a1ull);
}

TEST(Rng, BelowStaysInRangeAndCoversIt) {
  Rng rng(7);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i) {
    const uint64_t v = rng.Below(5);
    ASSERT_LT(v, 5u);
    ++counts[v];
  }
  for (int c : counts) {
    EXPECT_GT(c, 9500);
    EXPECT_LT(c, 10500);
  }
  EXPECT_EQ(rng.Below(1), 0u);
}

TEST(Rng, DerivedSeedsDifferPerIndexAndSeed) {
  std::set<uint64_t> seeds;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    for (uint64_t i = 0; i < 64; ++i) seeds.insert(DeriveSeed(seed, i));
  }
  EXPECT_EQ(seeds.size(), 4u * 64u);
  EXPECT_EQ(DeriveSeed(3, 9), DeriveSeed(3, 9));
}

}  // namespace
}  // namespace srmt::util

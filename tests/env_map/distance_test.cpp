// Plain BFS distance fields and the shared DistanceCache under concurrent access.
#include "env_server/map/distance.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "common/util/rng.hpp"
#include "env_server/map/maze.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

TEST(DistanceField, HandChecked) {
  const Grid g = Grid::FromString(
      "...\n"
      ".#.\n"
      "...");
  const DistanceField f(g, {0, 0});
  EXPECT_EQ(f.At({0, 0}), 0);
  EXPECT_EQ(f.At({2, 2}), 4);
  EXPECT_EQ(f.At({1, 2}), 3);
  EXPECT_EQ(f.At({1, 1}), kUnreachable);
  EXPECT_EQ(f.goal(), (Pos{0, 0}));
  EXPECT_INVALID_ARGUMENT(DistanceField(g, {1, 1}), "not a free cell");
}

TEST(DistanceCache, ConcurrentGetsShareFields) {
  const Grid a = GenerateMaze({30, 30, 0.4, 4, 0.8}, 1);
  const Grid b = GenerateMaze({30, 30, 0.4, 4, 0.8}, 2);
  std::vector<Pos> goals;
  for (int i = 0; i < a.size() && goals.size() < 12; i += 37) {
    if (a.IsFree(a.At(i)) && b.IsFree(b.At(i))) goals.push_back(a.At(i));
  }
  ASSERT_GE(goals.size(), 6u);
  DistanceCache cache;
  constexpr int kThreads = 6, kRounds = 200;
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      util::Rng rng{uint64_t(t)};
      for (int k = 0; k < kRounds; ++k) {
        const Grid& g = rng.Below(2) ? a : b;
        const Pos goal = goals[rng.Below(goals.size())];
        const auto field = cache.Get(g, goal);
        if (field->goal() != goal || field->values() != DistanceField(g, goal).values()) ++wrong;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(cache.size(), 2 * goals.size());
  EXPECT_EQ(cache.hits() + cache.misses(), uint64_t(kThreads * kRounds));
  // Concurrent first builds may each count a miss, but most lookups must hit.
  EXPECT_GE(cache.hits(), uint64_t(kThreads * kRounds) - uint64_t(kThreads) * 2 * goals.size());
  // Same (map, goal) gives the same shared field.
  EXPECT_EQ(cache.Get(a, goals[0]).get(), cache.Get(a, goals[0]).get());
}

TEST(DistanceCache, EvictsOldestHalfWhenFull) {
  const Grid g(4, 4);
  DistanceCache cache(4);
  auto kept = cache.Get(g, {0, 0});
  for (int c = 1; c < 4; ++c) cache.Get(g, {0, c});
  EXPECT_EQ(cache.size(), 4u);
  cache.Get(g, {1, 0});  // fifth: the two oldest go
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(kept->At({3, 3}), 6);  // a live field outlives eviction
  const uint64_t misses = cache.misses();
  cache.Get(g, {0, 0});
  EXPECT_EQ(cache.misses(), misses + 1);
}

}  // namespace
}  // namespace srmt::env

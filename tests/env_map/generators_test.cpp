// Seeded map generators: determinism, sizes, connectivity and the Bottleneck layout.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/util/rng.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/map/components.hpp"
#include "env_server/map/map_registry.hpp"
#include "env_server/map/maze.hpp"
#include "env_server/map/puzzle.hpp"
#include "env_server/map/random_map.hpp"
#include "env_server/map/warehouse.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

int CountObstacles(const Grid& g) {
  int n = 0;
  for (uint8_t o : g.obstacles()) n += o;
  return n;
}

TEST(GeneratorRng, IsFixedAcrossPlatforms) {
  // Pinned to an independent Python implementation of splitmix64 + xoshiro256**: a change here
  // changes every generated map, so it must be deliberate.
  util::Rng rng(42);
  EXPECT_EQ(rng.Next(), 0x15780b2e0c2ec716ull);
  EXPECT_EQ(rng.Next(), 0x6104d9866d113a7eull);
  util::Rng b(7);
  for (int i = 0; i < 1000; ++i) {
    const uint64_t v = b.Below(10);
    EXPECT_LT(v, 10u);
    const double u = b.Uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(RandomGrid, DeterministicSizedAndNearDensity) {
  const Grid a = GenerateRandomGrid(64, 48, 0.3, 1);
  EXPECT_EQ(a, GenerateRandomGrid(64, 48, 0.3, 1));
  EXPECT_NE(a, GenerateRandomGrid(64, 48, 0.3, 2));
  EXPECT_EQ(a.rows(), 64);
  EXPECT_EQ(a.cols(), 48);
  EXPECT_NEAR(CountObstacles(a) / double(a.size()), 0.3, 0.03);
  EXPECT_EQ(CountObstacles(GenerateRandomGrid(8, 8, 0.0, 3)), 0);
  EXPECT_EQ(CountObstacles(GenerateRandomGrid(8, 8, 1.0, 3)), 64);
  EXPECT_INVALID_ARGUMENT(GenerateRandomGrid(0, 8, 0.3, 1), "positive");
  EXPECT_INVALID_ARGUMENT(GenerateRandomGrid(8, 8, 1.5, 1), "density");
}

TEST(RandomMap, ToolboxStyleExactObstacleCount) {
  const RandomMapRangeSettings range;
  const RandomMapSettings s = range.Sample(11);
  EXPECT_GE(s.width, 17);
  EXPECT_LE(s.width, 21);
  EXPECT_GE(s.obstacle_density, 0.1);
  EXPECT_LT(s.obstacle_density, 0.3);
  const Grid g = GenerateRandomMap(s, 11);
  EXPECT_EQ(g.rows(), s.height);
  EXPECT_EQ(g.cols(), s.width);
  EXPECT_EQ(CountObstacles(g), int(s.width * s.height * s.obstacle_density));
  EXPECT_EQ(g, GenerateRandomMap(s, 11));
  EXPECT_NE(g, GenerateRandomMap(s, 12));
}

TEST(Maze, DeterministicSizedAndMostlyConnected) {
  // learn-to-follow's maze settings give 65x65 maps.
  const MazeSettings s{64, 64, 0.3, 4, 0.8};
  const Grid a = GenerateMaze(s, 5);
  EXPECT_EQ(a.rows(), 65);
  EXPECT_EQ(a.cols(), 65);
  EXPECT_EQ(a, GenerateMaze(s, 5));
  EXPECT_NE(a, GenerateMaze(s, 6));
  EXPECT_GT(CountObstacles(a), 0);
  // Walls only grow from even cells in two-cell steps, so odd-odd cells stay free.
  for (int r = 0; r < a.rows(); r += 2) {
    for (int c = 0; c < a.cols(); c += 2) EXPECT_TRUE(a.IsFree({r, c})) << r << "," << c;
  }
  const Components comp(a);
  EXPECT_GT(comp.Size(comp.Largest()), a.size() / 2);
  const MazeSettings sampled = MazeRangeSettings{}.Sample(3);
  EXPECT_GE(sampled.wall_components, 1);
  EXPECT_LE(sampled.wall_components, 8);
  EXPECT_EQ(GenerateMaze(sampled, 3).rows(), (sampled.height / 2) * 2 + 1);
  EXPECT_EQ(CountObstacles(GenerateMaze({9, 9, 0.5, 0, 0.8}, 1)), 0);
  EXPECT_INVALID_ARGUMENT(GenerateMaze({0, 9, 0.5, 2, 0.8}, 1), "positive");
}

TEST(Warehouse, DefaultLayoutAndMarkers) {
  const WarehouseConfig cfg;
  const Grid g = GenerateWarehouse(cfg);
  EXPECT_EQ(g.rows(), 3 * 6 + 2 * 5);
  EXPECT_EQ(g.cols(), 2 * 5 + 5 * 5 + 1 * 4);
  EXPECT_EQ(CountObstacles(g), 5 * 5 * 5 * 2);
  EXPECT_TRUE(g.IsObstacle({3, 5}));
  EXPECT_TRUE(g.IsFree({3, 10}));  // horizontal gap between shelves
  EXPECT_EQ(Components(g).count(), 1);
  ASSERT_FALSE(g.possible_agents_xy().empty());
  ASSERT_FALSE(g.possible_targets_xy().empty());
  for (Pos p : g.possible_agents_xy()) {
    EXPECT_TRUE(g.IsFree(p));
    EXPECT_TRUE(p.c < cfg.bottom_gap - 1 || p.c >= g.cols() - cfg.bottom_gap + 1);
    EXPECT_NE(p.r % 3, 0);
  }
  for (Pos p : g.possible_targets_xy()) {
    EXPECT_TRUE((p.r > 0 && g.IsObstacle({p.r - 1, p.c})) ||
                (p.r + 1 < g.rows() && g.IsObstacle({p.r + 1, p.c})));
  }
  // Each shelf row has free cells above and below along its whole length.
  EXPECT_EQ(g.possible_targets_xy().size(), size_t(5 * 5 * 5 * 2));
  EXPECT_INVALID_ARGUMENT(GenerateWarehouse({.vertical_gap = 1}), "vertical_gap");
}

TEST(Bottleneck, LayoutForShortAndLongCorridors) {
  for (int L : {3, 1000}) {
    SCOPED_TRACE(L);
    const BottleneckTask t = GenerateBottleneck(L, 17);
    const Grid& g = t.grid;
    ASSERT_EQ(g.rows(), 4 + L);
    ASSERT_EQ(g.cols(), 9);
    EXPECT_EQ(CountObstacles(g), 8 * L);
    for (int r = 0; r < g.rows(); ++r) {
      for (int c = 0; c < 9; ++c) {
        const bool room = r < 2 || r >= 2 + L;
        EXPECT_EQ(g.IsFree({r, c}), room || c == 4);
      }
    }
    EXPECT_EQ(Components(g).count(), 1);
    EXPECT_EQ(t.max_episode_steps, 2 * L + 100);
    EXPECT_LT(t.agents_xy[0].r, 2);
    EXPECT_GE(t.agents_xy[1].r, 2 + L);
    EXPECT_GE(t.targets_xy[0].r, 2 + L);
    EXPECT_LT(t.targets_xy[1].r, 2);
    for (int a = 0; a < 2; ++a) {
      EXPECT_TRUE(g.IsFree(t.agents_xy[a]));
      EXPECT_TRUE(g.IsFree(t.targets_xy[a]));
    }
  }
  const std::string l3 =
      ".........\n.........\n####.####\n####.####\n####.####\n.........\n.........";
  EXPECT_EQ(BottleneckGrid(3).ToString(), l3);  // as Aloriosa/srmt's bottlenecks9-v_corr-3_len
  // Same seed, same task; over seeds every room cell is used.
  const BottleneckTask a = GenerateBottleneck(5, 1), b = GenerateBottleneck(5, 1);
  EXPECT_EQ(a.agents_xy, b.agents_xy);
  EXPECT_EQ(a.targets_xy, b.targets_xy);
  std::set<Pos> starts;
  for (uint64_t seed = 0; seed < 500; ++seed)
    starts.insert(GenerateBottleneck(5, seed).agents_xy[0]);
  EXPECT_EQ(starts.size(), 18u);
  EXPECT_INVALID_ARGUMENT(BottleneckGrid(0), "corridor_length");
}

TEST(Puzzle, GeneratedAndBenchmarkPuzzlesAreCooperative) {
  const MapRegistry bench =
      MapRegistry::FromFile(testing::DataDir() / "pogema-benchmark/05-puzzles-maps.yaml");
  for (const std::string& name : bench.Names()) {
    EXPECT_TRUE(IsCooperativePuzzle(bench.Get(name))) << name;
  }
  EXPECT_FALSE(IsCooperativePuzzle(Grid(5, 5)));  // open room: no cut cell
  const PuzzleSettings s;
  std::set<std::string> distinct;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Grid g = GeneratePuzzle(s, seed);
    EXPECT_EQ(g.rows(), 5);
    EXPECT_EQ(g.cols(), 5);
    EXPECT_TRUE(IsCooperativePuzzle(g, s));
    EXPECT_EQ(Components(g).count(), 1);
    EXPECT_EQ(g, GeneratePuzzle(s, seed));
    distinct.insert(g.ToString());
  }
  EXPECT_GT(distinct.size(), 15u);
  EXPECT_INVALID_ARGUMENT(GeneratePuzzle({.size = 1}, 0), "size >= 2");
}

// Same seed, same map on every host and build: these hashes were produced by the -O3
// -march=native library and by an -O0 build without -march, and must match on any machine. A
// deliberate generator change updates them.
TEST(Generators, PinnedOutputsForSeed123) {
  EXPECT_EQ(GenerateRandomGrid(32, 32, 0.3, 123).Hash(), 0xa1074fb3a654f989ull);
  EXPECT_EQ(GenerateRandomMap(RandomMapRangeSettings{}.Sample(123), 123).Hash(),
            0x1c3a2e2279405181ull);
  EXPECT_EQ(GenerateMaze(MazeRangeSettings{17, 21, 17, 21, 0.1, 0.4, 4, 8}.Sample(123), 123).Hash(),
            0xe75ce966d6eb8a88ull);
  EXPECT_EQ(GeneratePuzzle({}, 123).Hash(), 0x6eb573f56633c961ull);
  EXPECT_EQ(GenerateWarehouse().Hash(), 0xb20febbb6b312d94ull);
  const BottleneckTask t = GenerateBottleneck(10, 123);
  EXPECT_EQ(t.agents_xy, (std::array<Pos, 2>{Pos{1, 7}, Pos{13, 5}}));
  EXPECT_EQ(t.targets_xy, (std::array<Pos, 2>{Pos{12, 4}, Pos{1, 4}}));
}

}  // namespace
}  // namespace srmt::env

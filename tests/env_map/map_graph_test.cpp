// MapGraph (GraphBLAS) against the plain kernels on every map source.
#include "env_server/map/map_graph.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "common/util/rng.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/map/components.hpp"
#include "env_server/map/distance.hpp"
#include "env_server/map/map_registry.hpp"
#include "env_server/map/maze.hpp"
#include "env_server/map/movingai.hpp"
#include "env_server/map/puzzle.hpp"
#include "env_server/map/random_map.hpp"
#include "env_server/map/warehouse.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

using testing::AssetDir;
using testing::DataDir;

// Components, and BFS fields from `goals_per_map` seeded free cells, agree between GraphBLAS
// and the plain kernels.
void ExpectGraphMatchesPlain(const Grid& grid, int goals_per_map, const std::string& what) {
  SCOPED_TRACE(what);
  const MapGraph graph(grid);
  const Components plain(grid);
  EXPECT_EQ(graph.ConnectedComponents(), plain);
  std::vector<int> free;
  for (int i = 0; i < grid.size(); ++i) {
    if (grid.obstacles()[i] == 0) free.push_back(i);
  }
  ASSERT_EQ(graph.num_vertices(), free.size());
  if (free.empty()) return;
  util::Rng rng(grid.Hash());
  for (int k = 0; k < goals_per_map; ++k) {
    const Pos goal = grid.At(free[rng.Below(free.size())]);
    const DistanceField field(grid, goal);
    ASSERT_EQ(graph.Distances(goal), field.values()) << "goal " << goal.r << "," << goal.c;
  }
}

// ctest runs each test in its own process, so here GrB_init really happens under contention.
TEST(MapGraph, ConcurrentFirstUseInitialisesOnce) {
  const Grid grid = GenerateRandomGrid(20, 20, 0.2, 4);
  const Pos goal = grid.At(Components(grid).Cells(Components(grid).Largest())[0]);
  const std::vector<int32_t> expect = DistanceField(grid, goal).values();
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      const MapGraph graph(grid);
      if (graph.Distances(goal) != expect) ++wrong;
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
}

TEST(MapGraph, SmallGraphStructure) {
  const Grid g = Grid::FromString(
      "..#.\n"
      ".##.\n"
      "#...");
  const MapGraph graph(g);
  EXPECT_EQ(graph.num_vertices(), 8u);
  // Edges: (0,0)-(0,1), (0,0)-(1,0), (0,3)-(1,3), (1,3)-(2,3), (2,1)-(2,2), (2,2)-(2,3).
  EXPECT_EQ(graph.num_edges(), 6u);
  EXPECT_EQ(graph.Vertex({0, 2}), -1);
  EXPECT_EQ(graph.Vertex({0, 3}), 2);
  EXPECT_EQ(graph.Cell(2), (Pos{0, 3}));
  EXPECT_EQ(graph.Vertex({5, 0}), -1);

  const Components comp = graph.ConnectedComponents();
  EXPECT_EQ(comp.count(), 2);
  EXPECT_EQ(comp.Label({0, 0}), 0);
  EXPECT_EQ(comp.Label({2, 1}), 1);
  EXPECT_EQ(comp.Label({0, 2}), kNoComponent);
  EXPECT_EQ(comp.Size(0), 3);
  EXPECT_EQ(comp.Size(1), 5);
  EXPECT_EQ(comp.Largest(), 1);
  EXPECT_EQ(std::vector<int32_t>(comp.Cells(0).begin(), comp.Cells(0).end()),
            (std::vector<int32_t>{0, 1, 4}));
  EXPECT_TRUE(comp.Connected({0, 3}, {2, 1}));
  EXPECT_FALSE(comp.Connected({0, 0}, {2, 1}));
  EXPECT_FALSE(comp.Connected({0, 0}, {0, 2}));
  EXPECT_FALSE(comp.Connected({0, 0}, {-1, 0}));

  const std::vector<int32_t> d = graph.Distances({2, 1});
  EXPECT_EQ(d[g.Index({0, 3})], 4);
  EXPECT_EQ(d[g.Index({0, 0})], kUnreachable);
  EXPECT_EQ(d[g.Index({1, 1})], kUnreachable);
  EXPECT_INVALID_ARGUMENT(graph.Distances({0, 2}), "not a free cell");
}

TEST(MapGraph, DegenerateGrids) {
  ExpectGraphMatchesPlain(Grid(1, 1), 1, "single cell");
  std::vector<uint8_t> walls(12, 1);
  const Grid blocked(3, 4, walls);
  const MapGraph graph(blocked);
  EXPECT_EQ(graph.num_vertices(), 0u);
  EXPECT_EQ(graph.ConnectedComponents().count(), 0);
  EXPECT_EQ(Components(blocked).Largest(), -1);
}

TEST(MapGraph, MatchesPlainOnStringAndMovingAiMaps) {
  ExpectGraphMatchesPlain(Grid::FromString("....#\n.#..#\n.#.#.\n...#."), 5, "string map");
  ExpectGraphMatchesPlain(LoadMovingAiMap(AssetDir() / "tiny.map"), 5, "tiny.map");
}

TEST(MapGraph, MatchesPlainOnEveryNamedMapFamily) {
  const std::pair<const char*, int> sets[] = {
      {"pogema-benchmark/01-random-maps.yaml", 2},
      {"pogema-benchmark/02-mazes-maps.yaml", 2},
      {"pogema-benchmark/03-warehouse-maps.yaml", 4},
      {"pogema-benchmark/04-movingai-maps.yaml", 2},
      {"pogema-benchmark/05-puzzles-maps.yaml", 3},
      {"pogema-benchmark/06-pathfinding-maps.yaml", 1},
      {"learn-to-follow/training-maps.yaml", 3},
      {"learn-to-follow/test-maps.yaml", 3},
  };
  for (const auto& [file, goals] : sets) {
    const MapRegistry reg = MapRegistry::FromFile(DataDir() / file);
    for (const std::string& name : reg.Names()) {
      ExpectGraphMatchesPlain(reg.Get(name), goals, std::string(file) + " " + name);
    }
  }
}

TEST(MapGraph, MatchesPlainOnEveryGenerator) {
  for (uint64_t seed = 0; seed < 4; ++seed) {
    ExpectGraphMatchesPlain(GenerateRandomGrid(24, 31, 0.35, seed), 3, "random grid");
    ExpectGraphMatchesPlain(GenerateRandomMap(RandomMapRangeSettings{}.Sample(seed), seed), 3,
                            "random map");
    ExpectGraphMatchesPlain(GenerateMaze({32, 32, 0.4, 4, 0.8}, seed), 3, "maze");
    ExpectGraphMatchesPlain(GeneratePuzzle({}, seed), 3, "puzzle");
    ExpectGraphMatchesPlain(GenerateBottleneck(3 + int(seed), seed).grid, 3, "bottleneck");
  }
  ExpectGraphMatchesPlain(GenerateWarehouse(), 3, "warehouse");
  ExpectGraphMatchesPlain(BottleneckGrid(1000), 2, "bottleneck L=1000");
}

TEST(MapGraph, BottleneckDistancesFollowTheCorridor) {
  const int L = 1000;
  const BottleneckTask t = GenerateBottleneck(L, 3);
  const MapGraph graph(t.grid);
  const std::vector<int32_t> d = graph.Distances(t.targets_xy[0]);
  const Pos s = t.agents_xy[0], g = t.targets_xy[0];
  // Through the corridor cell (1, 4) to (2 + L, 4): every path uses column 4.
  const int expect = std::abs(s.c - 4) + (1 - s.r) + (L + 1) + (g.r - (2 + L)) + std::abs(g.c - 4);
  EXPECT_EQ(d[t.grid.Index(s)], expect);
  EXPECT_TRUE(graph.ConnectedComponents().Connected(s, g));
}

TEST(MapGraph, ConcurrentQueriesOnOneGraph) {
  const Grid grid = GenerateMaze({40, 40, 0.4, 4, 0.8}, 9);
  const MapGraph graph(grid);
  const Components plain(grid);
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      util::Rng rng{uint64_t(t)};
      for (int k = 0; k < 5; ++k) {
        Pos goal;
        do {
          goal = grid.At(int(rng.Below(uint64_t(grid.size()))));
        } while (!grid.IsFree(goal));
        if (graph.Distances(goal) != DistanceField(grid, goal).values()) ++mismatches;
        if (!(graph.ConnectedComponents() == plain)) ++mismatches;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace srmt::env

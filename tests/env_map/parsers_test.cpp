// Map sources: POGEMA string maps, MovingAI files and the named map sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "env_server/map/grid.hpp"
#include "env_server/map/map_registry.hpp"
#include "env_server/map/movingai.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

using testing::AssetDir;
using testing::DataDir;

TEST(StringMap, ParsesObstaclesAndMarkers) {
  const Grid g = Grid::FromString("  .#@\n  $!.\n");
  EXPECT_EQ(g.rows(), 2);
  EXPECT_EQ(g.cols(), 3);
  EXPECT_TRUE(g.IsObstacle({0, 1}));
  EXPECT_TRUE(g.IsFree({0, 2}));
  // As POGEMA's str_map_to_list: '.' both, '@' start only, '$' goal only, '!' neither.
  EXPECT_EQ(g.possible_agents_xy(), (std::vector<Pos>{{0, 0}, {0, 2}, {1, 2}}));
  EXPECT_EQ(g.possible_targets_xy(), (std::vector<Pos>{{0, 0}, {1, 0}, {1, 2}}));
  EXPECT_EQ(g.ToString(), ".#.\n...");
  // Without '@', '$' or '!' there are no possible lists (POGEMA's None).
  EXPECT_TRUE(Grid::FromString("..\n.#").possible_agents_xy().empty());
  EXPECT_TRUE(Grid::FromString("..\n.#").possible_targets_xy().empty());
}

TEST(StringMap, LettersFixStartsAndGoalsInLetterOrder) {
  const Grid g = Grid::FromString("b.A\n#aB");
  EXPECT_EQ(g.marked_agents_xy(), (std::vector<Pos>{{1, 1}, {0, 0}}));
  EXPECT_EQ(g.marked_targets_xy(), (std::vector<Pos>{{0, 2}, {1, 2}}));
  EXPECT_TRUE(g.IsFree({0, 0}));
  EXPECT_TRUE(g.possible_agents_xy().empty());
  EXPECT_INVALID_ARGUMENT(Grid::FromString("a..\n..."), "1 agents", "0 goals");
  EXPECT_INVALID_ARGUMENT(Grid::FromString("aA@"), "mark either possible locations");
}

TEST(StringMap, WfiWarehouseCorridorsAreNeitherStartsNorGoals) {
  const MapRegistry reg =
      MapRegistry::FromFile(DataDir() / "pogema-benchmark/03-warehouse-maps.yaml");
  const Grid& w = reg.Get("wfi_warehouse");
  // 192 '@', 480 '$' and 606 '!' cells in the benchmark's string.
  EXPECT_EQ(w.possible_agents_xy().size(), 192u);
  EXPECT_EQ(w.possible_targets_xy().size(), 480u);
  for (Pos p : w.possible_agents_xy()) EXPECT_TRUE(p.c < 6 || p.c >= 40) << p.r << "," << p.c;
  EXPECT_EQ(std::count(w.obstacles().begin(), w.obstacles().end(), 0), 192 + 480 + 606);
}

TEST(StringMap, RejectsBadInput) {
  EXPECT_INVALID_ARGUMENT(Grid::FromString("...\n..\n"), "row 1", "2 cells");
  EXPECT_INVALID_ARGUMENT(Grid::FromString("..%\n"), "unknown character '%'", "row 0", "col 2");
  EXPECT_INVALID_ARGUMENT(Grid::FromString("\n \n"), "empty");
}

TEST(MovingAi, LoadsFixtureFile) {
  const Grid g = LoadMovingAiMap(AssetDir() / "tiny.map");
  ASSERT_EQ(g.rows(), 6);
  ASSERT_EQ(g.cols(), 8);
  EXPECT_EQ(g.ToString(),
            "........\n"
            ".###..#.\n"
            ".#...##.\n"
            "........\n"
            "##..#...\n"
            "........");
}

TEST(MovingAi, ParsesStringWithCrLfAndAnyHeaderOrder) {
  const Grid g = ParseMovingAiMap("width 3\r\nheight 2\r\ntype octile\r\nmap\r\n.@.\r\nGTS\r\n");
  EXPECT_EQ(g.ToString(), ".#.\n.#.");
}

TEST(MovingAi, RejectsBadInput) {
  const std::string header = "type octile\nheight 2\nwidth 3\nmap\n";
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap(header + "...\n..\n", "m.map"), "m.map:6",
                          "row 1 has 2 cells, width is 3");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap(header + "...\n.x.\n", "m.map"), "m.map:6",
                          "unknown character 'x' at row 1, col 1");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap(header + "...\n"), "has 1 rows, height is 2");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap(header + "...\n...\n...\n"), "more than height");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type octile\nwidth 3\nmap\n...\n"),
                          "missing header field 'height'");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type octile\nheight 1\nmap\n...\n"),
                          "missing header field 'width'");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("height 1\nwidth 3\nmap\n...\n"),
                          "missing header field 'type'");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type octile\nheight 1\nwidth 3\n"),
                          "missing 'map' line");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type octile\nheight -1\nwidth 3\nmap\n"),
                          "'height' must be a positive integer");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type hex\nheight 1\nwidth 3\nmap\n...\n"),
                          "'type' must be 'octile'");
  EXPECT_INVALID_ARGUMENT(ParseMovingAiMap("type octile\ndepth 1\n"), "unknown header field");
  EXPECT_INVALID_ARGUMENT(LoadMovingAiMap(AssetDir() / "no-such.map"), "no-such.map",
                          "cannot open");
}

TEST(MapRegistry, LoadsEveryBenchmarkMapSet) {
  const std::pair<const char*, size_t> sets[] = {
      {"pogema-benchmark/01-random-maps.yaml", 128},
      {"pogema-benchmark/02-mazes-maps.yaml", 128},
      {"pogema-benchmark/03-warehouse-maps.yaml", 1},
      {"pogema-benchmark/04-movingai-maps.yaml", 128},
      {"pogema-benchmark/05-puzzles-maps.yaml", 16},
      {"pogema-benchmark/06-pathfinding-maps.yaml", 8},
      {"learn-to-follow/training-maps.yaml", 40},
      {"learn-to-follow/test-maps.yaml", 57},
  };
  for (const auto& [file, count] : sets) {
    const MapRegistry reg = MapRegistry::FromFile(DataDir() / file);
    EXPECT_EQ(reg.size(), count) << file;
  }
  const MapRegistry warehouse =
      MapRegistry::FromFile(DataDir() / "pogema-benchmark/03-warehouse-maps.yaml");
  const Grid& w = warehouse.Get("wfi_warehouse");
  EXPECT_EQ(w.rows(), 33);
  EXPECT_EQ(w.cols(), 46);
  EXPECT_FALSE(w.possible_agents_xy().empty());
  EXPECT_FALSE(w.possible_targets_xy().empty());

  const MapRegistry city =
      MapRegistry::FromFile(DataDir() / "pogema-benchmark/06-pathfinding-maps.yaml");
  EXPECT_EQ(city.Get("Berlin_1_256").rows(), 256);
  EXPECT_EQ(city.Names().front(), "Berlin_1_256");  // sorted
}

TEST(MapRegistry, LooksUpAndListsNames) {
  MapRegistry reg;
  reg.LoadString("b: |-\n  ..\n  .#\na: |-\n  ...\n", "two.yaml");
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(reg.Contains("b"));
  EXPECT_TRUE(reg.Get("b").IsObstacle({1, 1}));
  EXPECT_INVALID_ARGUMENT(reg.Get("c"), "unknown map name 'c'");
  EXPECT_INVALID_ARGUMENT(reg.LoadString("a: |-\n  .\n", "again.yaml"), "again.yaml:1",
                          "'a' is already registered");
}

TEST(MapRegistry, RejectsBadInput) {
  MapRegistry reg;
  EXPECT_INVALID_ARGUMENT(reg.LoadString("m: |-\n  ...\n  ..\n", "r.yaml"), "r.yaml:1", "map 'm'",
                          "row 1 has 2 cells");
  EXPECT_INVALID_ARGUMENT(reg.LoadString("m: |-\n  .?.\n", "u.yaml"), "map 'm'",
                          "unknown character '?'");
  EXPECT_INVALID_ARGUMENT(reg.LoadString("- a\n- b\n", "l.yaml"), "l.yaml:1", "dict");
  EXPECT_INVALID_ARGUMENT(reg.LoadString("m: [1, 2]\n", "s.yaml"), "map 'm' must be a string");
  EXPECT_INVALID_ARGUMENT(reg.LoadString("m: [1, 2\n", "y.yaml"), "y.yaml", "YAML syntax error");
  EXPECT_INVALID_ARGUMENT(reg.LoadFile(DataDir() / "no-such-maps.yaml"), "no-such-maps.yaml",
                          "cannot open");
  EXPECT_EQ(reg.size(), 0u);
}

}  // namespace
}  // namespace srmt::env

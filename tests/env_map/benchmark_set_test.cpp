// The pogema-benchmark evaluation configs: environment section, scenarios, instance order.
#include "env_server/map/benchmark_set.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <map>

#include "env_server/map/map_registry.hpp"
#include "env_server/map/task_check.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

using testing::AssetDir;
using testing::DataDir;

MapRegistry MiniMaps() { return MapRegistry::FromFile(AssetDir() / "mini-maps.yaml"); }

TEST(BenchmarkSet, ExpandsGridSearchAroundScenarios) {
  const BenchmarkSet set =
      BenchmarkSet::Load(AssetDir() / "mini-lmapf.yaml", MiniMaps(), BenchmarkEpisodes::kScenarios);
  ASSERT_EQ(set.scenarios().size(), 2u);
  const EnvironmentParam* seeds = set.FindParam("seed");
  ASSERT_NE(seeds, nullptr);
  EXPECT_TRUE(seeds->grid_search);
  EXPECT_EQ(seeds->values, (std::vector<std::string>{"0", "1"}));
  ASSERT_NE(set.FindParam("name"), nullptr);
  EXPECT_EQ(set.FindParam("name")->values[0], "Environment");

  // seed and map_name come from the scenarios; num_agents x obs_radius (last fastest) outside.
  ASSERT_EQ(set.size(), 8u);
  const int expect_agents[] = {1, 1, 1, 1, 2, 2, 2, 2};  // 3 requested, 2 in the scenarios
  const int expect_radius[] = {2, 2, 5, 5, 2, 2, 5, 5};
  for (size_t i = 0; i < set.size(); ++i) {
    const BenchmarkInstance inst = set.Instance(i);
    SCOPED_TRACE(i);
    EXPECT_EQ(inst.scenario, i % 2 == 0 ? "Scenario-0" : "Scenario-1");
    EXPECT_EQ(inst.map_name, i % 2 == 0 ? "corner" : "line");
    EXPECT_EQ(inst.seed, i % 2 == 0 ? 7 : 8);
    EXPECT_EQ(inst.num_agents, expect_agents[i]);
    EXPECT_EQ(inst.agents_xy.size(), size_t(expect_agents[i]));
    EXPECT_EQ(inst.targets_xy.size(), size_t(expect_agents[i]));
    EXPECT_EQ(inst.obs_radius, expect_radius[i]);
    EXPECT_EQ(inst.collision_system, "soft");
    EXPECT_EQ(inst.on_target, "restart");
    EXPECT_EQ(inst.observation_type, "default");  // POGEMA's default where the config is silent
    EXPECT_EQ(inst.max_episode_steps, 32);
  }
  const BenchmarkInstance last = set.Instance(7);
  EXPECT_EQ(last.grid, MiniMaps().Get("line"));
  EXPECT_EQ(last.agents_xy, (std::vector<Pos>{{0, 4}, {0, 0}}));
  EXPECT_EQ(last.targets_xy, (std::vector<std::vector<Pos>>{{{0, 1}}, {{0, 2}, {0, 3}}}));
  EXPECT_EQ(set.Instance(0).targets_xy, (std::vector<std::vector<Pos>>{{{2, 0}, {0, 3}, {1, 0}}}));
}

TEST(BenchmarkSet, GeneratedEpisodesIgnoreScenariosAndExpandEveryGridSearch) {
  const BenchmarkSet set = BenchmarkSet::Load(AssetDir() / "mini-lmapf.yaml", MiniMaps());
  ASSERT_EQ(set.scenarios().size(), 2u);  // parsed and checked, not used
  // map_name x num_agents x obs_radius x seed, last fastest.
  ASSERT_EQ(set.size(), 16u);
  for (size_t i = 0; i < set.size(); ++i) {
    const BenchmarkInstance inst = set.Instance(i);
    SCOPED_TRACE(i);
    EXPECT_TRUE(inst.scenario.empty());
    EXPECT_EQ(inst.map_name, i < 8 ? "corner" : "line");
    EXPECT_EQ(inst.num_agents, (i / 4) % 2 == 0 ? 1 : 3);
    EXPECT_EQ(inst.obs_radius, (i / 2) % 2 == 0 ? 2 : 5);
    EXPECT_EQ(inst.seed, int64_t(i % 2));
    EXPECT_TRUE(inst.agents_xy.empty());
    EXPECT_TRUE(inst.targets_xy.empty());
  }
}

TEST(BenchmarkSet, WithoutScenariosExpandsEveryGridSearch) {
  const BenchmarkSet set = BenchmarkSet::Load(AssetDir() / "mini-mapf.yaml", MiniMaps());
  ASSERT_EQ(set.size(), 6u);
  const char* maps[] = {"corner", "corner", "corner", "line", "line", "line"};
  for (size_t i = 0; i < set.size(); ++i) {
    const BenchmarkInstance inst = set.Instance(i);
    EXPECT_EQ(inst.map_name, maps[i]);
    EXPECT_EQ(inst.seed, int64_t(3 + i % 3));
    EXPECT_EQ(inst.num_agents, 2);
    EXPECT_TRUE(inst.agents_xy.empty());
    EXPECT_EQ(inst.collision_system, "priority");
    EXPECT_EQ(inst.on_target, "nothing");
    EXPECT_EQ(inst.max_episode_steps, 64);
    EXPECT_EQ(inst.obs_radius, 5);
  }
}

TEST(BenchmarkSet, RejectsBadInput) {
  const MapRegistry maps = MiniMaps();
  auto parse = [&](const std::string& text) { return BenchmarkSet::Parse(text, "c.yaml", maps); };
  const std::string env = "environment:\n  map_name: corner\n";
  EXPECT_INVALID_ARGUMENT(parse("algorithms: {}\n"), "c.yaml:1", "missing key 'environment'");
  EXPECT_INVALID_ARGUMENT(parse("environment:\n  num_agents: many\n  map_name: corner\n"),
                          "c.yaml:2", "'environment.num_agents' must be an integer", "many");
  EXPECT_INVALID_ARGUMENT(parse("environment:\n  seed: {grid_search: [1, x]}\n"),
                          "'environment.seed' must be an integer", "'x'");
  EXPECT_INVALID_ARGUMENT(parse("environment:\n  seed: {grid_search: []}\n"),
                          "'environment.seed' must be a scalar or a dict");
  EXPECT_INVALID_ARGUMENT(parse("environment:\n  map_name: nowhere\n"),
                          "unknown map name 'nowhere'");
  EXPECT_INVALID_ARGUMENT(parse("environment:\n  num_agents: 1\n"),
                          "missing key 'environment.map_name'");
  EXPECT_INVALID_ARGUMENT(
      parse(env + "scenarios:\n  S:\n    map_name: corner\n    agents_xy: [[0, 0]]\n"), "c.yaml:5",
      "missing key 'targets_xy' in scenario 'S'");
  EXPECT_INVALID_ARGUMENT(
      parse(env +
            "scenarios:\n  S:\n    map_name: nowhere\n    agents_xy: []\n    targets_xy: []\n"),
      "c.yaml:5", "scenario 'S': unknown map name 'nowhere'");
  EXPECT_INVALID_ARGUMENT(parse(env + "scenarios:\n  S:\n    map_name: corner\n"
                                      "    agents_xy: [[1, 1]]\n    targets_xy: [[0, 0]]\n"),
                          "c.yaml:6", "agents_xy (1, 1) is an obstacle of map 'corner'");
  EXPECT_INVALID_ARGUMENT(
      parse(env + "scenarios:\n  S:\n    map_name: corner\n"
                  "    agents_xy: [[0, 0]]\n    targets_xy: [[[0, 1], [9, 0]]]\n"),
      "c.yaml:7", "targets_xy (9, 0) is outside of map 'corner'");
  EXPECT_INVALID_ARGUMENT(
      parse(env + "scenarios:\n  S:\n    map_name: corner\n"
                  "    agents_xy: [[0, 0], [0, 1]]\n    targets_xy: [[0, 2]]\n"),
      "1 targets_xy for 2 agents_xy");
  EXPECT_INVALID_ARGUMENT(parse(env + "scenarios:\n  S:\n    map_name: corner\n"
                                      "    agents_xy: [[0, 0, 1]]\n    targets_xy: [[0, 2]]\n"),
                          "'agents_xy' must hold [row, col] pairs");
  // POGEMA's GridConfig ranges, in grid searches too.
  EXPECT_INVALID_ARGUMENT(parse(env + "  num_agents: 0\n"), "c.yaml:3",
                          "'environment.num_agents' must be in [1, 10000000]", "got 0");
  EXPECT_INVALID_ARGUMENT(parse(env + "  num_agents: {grid_search: [8, -2]}\n"),
                          "'environment.num_agents' must be in [1, 10000000]", "got -2");
  EXPECT_INVALID_ARGUMENT(parse(env + "  obs_radius: 129\n"),
                          "'environment.obs_radius' must be in [1, 128]");
  EXPECT_INVALID_ARGUMENT(parse(env + "  seed: -1\n"), "'environment.seed' must be in [0, ");
  EXPECT_INVALID_ARGUMENT(parse(env + "  max_episode_steps: 0\n"),
                          "'environment.max_episode_steps' must be in [1, ");
  // Keys that would change the instances in a way the loader does not reproduce.
  EXPECT_INVALID_ARGUMENT(parse(env + "  agents_xy: [[0, 0]]\n"), "c.yaml:3",
                          "'environment.agents_xy' is a POGEMA key this loader does not support");
  EXPECT_INVALID_ARGUMENT(parse(env + "  map: '..'\n"), "'environment.map' is a POGEMA key");
  EXPECT_INVALID_ARGUMENT(parse(env + "  persistent: true\n"),
                          "'environment.persistent': only false is supported");
  EXPECT_INVALID_ARGUMENT(parse("environment: [1\n"), "c.yaml", "YAML syntax error");
  EXPECT_INVALID_ARGUMENT(BenchmarkSet::Load(AssetDir() / "missing-mapf.yaml", maps),
                          "missing-mapf.yaml", "cannot open");
}

// POGEMA's pydantic models ignore keys they do not know; so does the loader, with a note each.
TEST(BenchmarkSet, IgnoresUnknownKeysWithANoteAsPogemaDoes) {
  const MapRegistry maps = MiniMaps();
  const BenchmarkSet set = BenchmarkSet::Parse(
      "environment:\n  name: Environment\n  map_name: corner\n  with_animation: false\n"
      "  persistent: false\n  density: 0.3\n  num_agnets: 4\n  colour: {r: 1}\n"
      "  layout: {grid_search: [a, b]}\n",
      "c.yaml", maps);
  ASSERT_EQ(set.notes().size(), 3u);
  EXPECT_NE(set.notes()[0].find("c.yaml:7"), std::string::npos) << set.notes()[0];
  EXPECT_NE(set.notes()[0].find("'environment.num_agnets' is not a POGEMA environment key; "
                                "ignored"),
            std::string::npos)
      << set.notes()[0];
  EXPECT_NE(set.notes()[1].find("'environment.colour'"), std::string::npos);
  EXPECT_NE(set.notes()[2].find("'environment.layout'"), std::string::npos);
  // The unknown grid search still multiplies the instances, as the toolbox expands it.
  EXPECT_EQ(set.size(), 2u);
  EXPECT_EQ(set.Instance(0).num_agents, 1);  // the misspelt key did not set it
  EXPECT_EQ(set.FindParam("colour"), nullptr);
}

struct SetCase {
  const char* maps;
  const char* config;
  size_t instances;
  int first_num_agents;
  int max_episode_steps;
  const char* on_target;
};

TEST(BenchmarkSet, LoadsEveryPogemaBenchmarkConfig) {
  const SetCase cases[] = {
      {"01-random", "01-random-mapf", 768, 8, 128, "nothing"},
      {"01-random", "01-random-lmapf", 768, 8, 256, "restart"},
      {"02-mazes", "02-mazes-mapf", 768, 8, 128, "nothing"},
      {"02-mazes", "02-mazes-lmapf", 768, 8, 128, "restart"},
      {"03-warehouse", "03-warehouse-lmapf", 768, 32, 256, "restart"},
      {"04-movingai", "04-movingai-lmapf", 512, 64, 256, "restart"},
      {"05-puzzles", "05-puzzles-mapf", 480, 2, 128, "nothing"},
      {"05-puzzles", "05-puzzles-lmapf", 480, 2, 256, "restart"},
      {"06-pathfinding", "06-pathfinding-mapf", 80, 1, 2048, "nothing"},
  };
  const auto dir = DataDir() / "pogema-benchmark";
  for (const SetCase& c : cases) {
    SCOPED_TRACE(c.config);
    const MapRegistry maps = MapRegistry::FromFile(dir / (std::string(c.maps) + "-maps.yaml"));
    const auto t0 = std::chrono::steady_clock::now();
    const BenchmarkSet set = BenchmarkSet::Load(dir / (std::string(c.config) + ".yaml"), maps,
                                                BenchmarkEpisodes::kScenarios);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %4zu instances, loaded in %.3f s\n", c.config, set.size(), seconds);
    ASSERT_EQ(set.size(), c.instances);
    EXPECT_TRUE(set.notes().empty()) << set.notes().front();  // no key POGEMA does not know
    const BenchmarkInstance first = set.Instance(0);
    EXPECT_EQ(first.num_agents, c.first_num_agents);
    EXPECT_EQ(first.collision_system, "soft");
    EXPECT_EQ(first.on_target, c.on_target);
    EXPECT_EQ(first.max_episode_steps, c.max_episode_steps);
    // Every scenario, with all its agents, is a valid task on its map.
    std::map<std::string, Components> components;
    for (const BenchmarkScenario& s : set.scenarios()) {
      const Grid& grid = maps.Get(s.map_name);
      auto it = components.try_emplace(s.map_name, grid).first;
      const auto problems = FindTaskProblems(grid, it->second, s.agents_xy, s.targets_xy);
      EXPECT_TRUE(problems.empty()) << s.name << ": " << problems.front();
    }
    // The last instance uses the largest agent count the scenarios carry.
    const BenchmarkInstance last = set.Instance(set.size() - 1);
    EXPECT_EQ(size_t(last.num_agents), set.scenarios().back().agents_xy.size());
    for (const BenchmarkInstance& inst : {first, last}) {
      EXPECT_EQ(inst.grid, maps.Get(inst.map_name));
      ASSERT_EQ(inst.targets_xy.size(), inst.agents_xy.size());
      for (size_t a = 0; a < inst.agents_xy.size(); ++a) {
        EXPECT_TRUE(inst.grid.IsFree(inst.agents_xy[a]));
        ASSERT_FALSE(inst.targets_xy[a].empty());
        if (std::string(c.on_target) != "restart") {
          EXPECT_EQ(inst.targets_xy[a].size(), 1u);
        }
      }
    }
    // The published results' episodes: as many instances, every one generated from its seed.
    const BenchmarkSet generated =
        BenchmarkSet::Load(dir / (std::string(c.config) + ".yaml"), maps);
    ASSERT_EQ(generated.size(), c.instances);
    for (size_t i = 0; i < generated.size(); i += 97) {
      const BenchmarkInstance inst = generated.Instance(i);
      EXPECT_TRUE(inst.agents_xy.empty());
      EXPECT_TRUE(inst.seed.has_value());
      EXPECT_EQ(inst.grid, maps.Get(inst.map_name));
    }
  }
}

TEST(BenchmarkSet, MatchesKnownScenarioValues) {
  const auto dir = DataDir() / "pogema-benchmark";
  const MapRegistry maps = MapRegistry::FromFile(dir / "04-movingai-maps.yaml");
  const BenchmarkSet set =
      BenchmarkSet::Load(dir / "04-movingai-lmapf.yaml", maps, BenchmarkEpisodes::kScenarios);
  // Values read from the YAML file with PyYAML.
  const BenchmarkScenario& s = set.scenarios()[5];
  EXPECT_EQ(s.name, "Scenario-389");
  EXPECT_EQ(s.map_name, "Berlin_1_256_05");
  EXPECT_EQ(s.seed, 0);
  EXPECT_EQ(s.agents_xy[0], (Pos{1, 20}));
  EXPECT_EQ(s.agents_xy[1], (Pos{32, 15}));
  ASSERT_EQ(s.targets_xy[1].size(), 6u);
  EXPECT_EQ(s.targets_xy[1][2], (Pos{53, 19}));
  // Instance 128 + 5: the second num_agents value (128) on scenario 5.
  const BenchmarkInstance inst = set.Instance(128 + 5);
  EXPECT_EQ(inst.scenario, "Scenario-389");
  EXPECT_EQ(inst.num_agents, 128);
  EXPECT_EQ(inst.grid.rows(), 64);
}

}  // namespace
}  // namespace srmt::env

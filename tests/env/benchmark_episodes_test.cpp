// The benchmark's own episodes: a map, an agent count and a seed, no positions, give POGEMA's
// starts and every lifelong goal. Two oracles: the benchmark's scenario files (the episode
// POGEMA generates for each map at the set's largest agent count, goal sequences as
// get_lifelong_targets_xy writes them), and POGEMA 2.0 / 1.3 runs recorded step by step by
// tests/tools/record_pogema_episodes.py.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "env_server/env/environment.hpp"
#include "env_server/map/benchmark_set.hpp"
#include "env_server/map/map_registry.hpp"

namespace srmt::env {
namespace {

const std::filesystem::path kSource = SRMT_SOURCE_DIR;

std::string Str(const std::vector<Pos>& v) {
  std::string s;
  for (Pos p : v) s += "[" + std::to_string(p.r) + "," + std::to_string(p.c) + "]";
  return s;
}

// Not 03-warehouse: its scenario file starts agents on '$' and '!' cells and sends them to '@'
// and '!' cells, which no POGEMA does with this map ('@' starts, '$' goals, '!' neither; see
// the recorded POGEMA runs below), so it was written by another reading of the markers.
TEST(BenchmarkEpisodes, EveryScenarioFileEpisodeIsTheOneGeneratedFromItsSeed) {
  const char* sets[] = {"01-random", "02-mazes", "04-movingai", "05-puzzles"};
  size_t scenarios = 0, goals = 0;
  for (const char* set : sets) {
    SCOPED_TRACE(set);
    const auto dir = kSource / "data" / "pogema-benchmark";
    const MapRegistry maps = MapRegistry::FromFile(dir / (std::string(set) + "-maps.yaml"));
    const BenchmarkSet config = BenchmarkSet::Load(dir / (std::string(set) + "-lmapf.yaml"), maps);
    const int max_steps = std::stoi(config.FindParam("max_episode_steps")->values[0]);
    for (const BenchmarkScenario& s : config.scenarios()) {
      SCOPED_TRACE(s.name);
      EnvConfig c;
      c.collision_system = CollisionSystem::kSoft;
      c.on_target = OnTarget::kRestart;
      c.max_episode_steps = max_steps;
      c.num_agents = int(s.agents_xy.size());
      c.seed = uint64_t(s.seed.value_or(0));
      Environment env(maps.Get(s.map_name), c);
      EnvBuffers buffers(env.num_agents(), env.obs_radius());
      env.Reset(buffers.view());
      ASSERT_EQ(env.positions(), s.agents_xy) << Str(env.positions());
      const auto sequences = env.LifelongTargets();
      ASSERT_EQ(sequences.size(), s.targets_xy.size());
      for (size_t a = 0; a < sequences.size(); ++a) {
        ASSERT_EQ(sequences[a], s.targets_xy[a]) << "agent " << a << ": " << Str(sequences[a]);
        goals += sequences[a].size();
      }
      ++scenarios;
    }
  }
  EXPECT_EQ(scenarios, 128u * 3 + 160u);
  std::printf("%zu scenarios, %zu goals equal\n", scenarios, goals);
}

}  // namespace
}  // namespace srmt::env

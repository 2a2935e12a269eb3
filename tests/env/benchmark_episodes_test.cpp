// The benchmark's own episodes: a map, an agent count and a seed, no positions, give POGEMA's
// starts and every lifelong goal. Two oracles: the benchmark's scenario files (the episode
// POGEMA generates for each map at the set's largest agent count, goal sequences as
// get_lifelong_targets_xy writes them), and POGEMA 2.0 / 1.3 runs recorded step by step by
// tests/tools/record_pogema_episodes.py.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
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

// Every recorded step of POGEMA on benchmark instances given only by map, agent count and
// seed: starts and goals at t = 0, then positions and current goals after each action row.
// `view_radius` > 0 runs the episodes with that obs_radius (a policy's smaller view, as
// srmt_eval sets it) and the recorded one as episode_obs_radius.
void ExpectRecordedEpisodesMatch(const std::string& file, PogemaVersion version,
                                 int view_radius = 0) {
  std::ifstream in(kSource / "tests" / "assets" / "pogema-episodes" / file);
  ASSERT_TRUE(in) << file;
  std::map<std::string, int> per_set;
  size_t steps = 0, goal_changes = 0;
  std::string text;
  while (std::getline(in, text)) {
    const auto line = nlohmann::json::parse(text);
    const auto& sc = line.at("scenario");
    SCOPED_TRACE(line.at("set").get<std::string>() + " " + line.at("map_name").get<std::string>() +
                 " agents " + std::to_string(sc.at("num_agents").get<int>()) + " seed " +
                 std::to_string(sc.at("seed").get<uint64_t>()));
    ASSERT_EQ(line.at("pogema_version").get<std::string>(), ToString(version));
    EnvConfig c;
    c.collision_system = ParseCollisionSystem(sc.at("collision_system").get<std::string>());
    c.on_target = ParseOnTarget(sc.at("on_target").get<std::string>());
    c.obs_radius = sc.at("obs_radius").get<int>();
    c.max_episode_steps = sc.at("max_episode_steps").get<int>();
    c.num_agents = sc.at("num_agents").get<int>();
    c.seed = sc.at("seed").get<uint64_t>();
    c.pogema_version = version;
    if (view_radius > 0) {
      c.episode_obs_radius = c.obs_radius;
      c.obs_radius = view_radius;
    }
    Environment env(Grid::FromString(sc.at("grid").get<std::string>()), c);
    EnvBuffers buffers(env.num_agents(), env.obs_radius());
    env.Reset(buffers.view());
    auto as_pos = [](const nlohmann::json& v) {
      std::vector<Pos> out;
      for (const auto& p : v) out.push_back({p.at(0).get<int>(), p.at(1).get<int>()});
      return out;
    };
    const auto& want = line.at("pogema");
    const auto& actions = sc.at("actions");
    ASSERT_GE(want.size(), 2u);
    std::vector<Pos> last_targets;
    for (size_t t = 0; t < want.size(); ++t) {
      SCOPED_TRACE("t = " + std::to_string(t));
      if (t > 0) {
        env.Step(actions.at(t - 1).get<std::vector<int32_t>>(), buffers.view());
        ++steps;
      }
      ASSERT_EQ(env.positions(), as_pos(want[t].at("positions"))) << Str(env.positions());
      ASSERT_EQ(env.targets(), as_pos(want[t].at("targets"))) << Str(env.targets());
      for (size_t a = 0; a < last_targets.size(); ++a) {
        goal_changes += last_targets[a] != env.targets()[a];
      }
      last_targets = env.targets();
    }
    ++per_set[line.at("set").get<std::string>()];
  }
  EXPECT_EQ(per_set.size(), 6u);
  for (const auto& [set, count] : per_set) EXPECT_GE(count, 3) << set;
  EXPECT_GT(goal_changes, 1000u);
  std::printf("%s: %zu steps, %zu new goals equal\n", file.c_str(), steps, goal_changes);
}

TEST(BenchmarkEpisodes, RecordedPogema20EpisodesReplayExactly) {
  ExpectRecordedEpisodesMatch("pogema-2.0.jsonl", PogemaVersion::k2_0);
}

TEST(BenchmarkEpisodes, RecordedPogema13EpisodesReplayExactly) {
  ExpectRecordedEpisodesMatch("pogema-1.3.jsonl", PogemaVersion::k1_3);
}

// On a marker map POGEMA redraws a goal that equals the agent's cell shifted by the padding
// (environment.cpp), so the goal stream depends on the radius: a smaller view keeps the
// episode's radius as episode_obs_radius and so its goals.
TEST(BenchmarkEpisodes, PossibleTargetDrawsDependOnTheEpisodeRadiusOnly) {
  std::string map;
  for (int r = 0; r < 12; ++r) map += std::string(r == 0 ? "!" : ".") + std::string(11, '.') + "\n";
  auto goals = [&map](int obs_radius, int episode_radius, uint64_t seed) {
    EnvConfig c;
    c.on_target = OnTarget::kRestart;
    c.num_agents = 3;
    c.seed = seed;
    c.max_episode_steps = 4000;
    c.obs_radius = obs_radius;
    c.episode_obs_radius = episode_radius;
    Environment env(Grid::FromString(map), c);
    EnvBuffers buffers(env.num_agents(), env.obs_radius());
    env.Reset(buffers.view());
    return env.LifelongTargets();
  };
  int differ = 0;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    const auto at5 = goals(5, 0, seed);
    EXPECT_EQ(goals(3, 5, seed), at5) << seed;
    differ += goals(3, 0, seed) != at5;
  }
  EXPECT_GE(differ, 6);
}

// srmt_eval runs the lite SRMT with a 7x7 view (obs_radius 3) on the benchmark's radius-5
// episodes: moves, collisions and goal draws must not depend on the view. (These recordings
// never hit the radius-dependent possible-target redraw, so episode_obs_radius itself is
// checked by PossibleTargetDrawsDependOnTheEpisodeRadiusOnly above.)
TEST(BenchmarkEpisodes, ASmallerViewRunsTheSameEpisodes) {
  ExpectRecordedEpisodesMatch("pogema-1.3.jsonl", PogemaVersion::k1_3, 3);
}

}  // namespace
}  // namespace srmt::env

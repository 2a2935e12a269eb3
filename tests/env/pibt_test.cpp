// PIBT: plans free of vertex and swap conflicts that every collision system executes as planned,
// over 10^4 steps on dense random maps; and it keeps agents reaching goals.
#include "env_server/env/pibt.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "env_server/env/environment.hpp"
#include "env_server/map/random_map.hpp"

namespace srmt::env {
namespace {

struct DenseRun {
  int64_t goals = 0;
  int64_t moves = 0;
};

// `episodes` lifelong episodes of `steps` steps on 16x16 maps with 30% obstacles and `agents`
// agents; every step checks the plan and that the environment carried it out exactly.
DenseRun RunDense(CollisionSystem collisions, int episodes, int steps, int agents) {
  DenseRun run;
  for (int e = 0; e < episodes; ++e) {
    const Grid grid = GenerateRandomMap({16, 16, 0.3}, uint64_t(100 + e));
    EnvConfig config;
    config.num_agents = agents;
    config.collision_system = collisions;
    config.on_target = OnTarget::kRestart;
    config.max_episode_steps = steps;
    config.seed = uint64_t(e);
    Environment env(grid, config);
    EnvBuffers buffers(env.num_agents(), env.obs_radius());
    env.Reset(buffers.view());
    PibtPolicy pibt{static_cast<uint64_t>(e)};
    pibt.Reset(uint64_t(e));
    PolicyView view;
    std::vector<int32_t> actions(static_cast<size_t>(agents));
    for (int t = 0; t < steps; ++t) {
      const auto before = env.positions();
      pibt.Act(view.Read(env), actions);
      const std::vector<int32_t> planned = pibt.planned();
      std::set<int32_t> cells(planned.begin(), planned.end());
      EXPECT_EQ(cells.size(), planned.size()) << "vertex conflict at step " << t;
      for (int i = 0; i < agents; ++i) {
        for (int j = i + 1; j < agents; ++j) {
          const bool swap = planned[size_t(i)] == grid.Index(before[size_t(j)]) &&
                            planned[size_t(j)] == grid.Index(before[size_t(i)]);
          EXPECT_FALSE(swap) << "agents " << i << " and " << j << " swap at step " << t;
        }
      }
      env.Step(actions, buffers.view());
      for (int i = 0; i < agents; ++i) {
        EXPECT_EQ(grid.Index(env.position(i)), planned[size_t(i)])
            << "agent " << i << " did not move as planned at step " << t << " ("
            << ToString(collisions) << ")";
        run.moves += actions[size_t(i)] != 0;
      }
      if (env.done()) break;
    }
    run.goals += env.metrics().goals_reached;
  }
  return run;
}

TEST(Pibt, NoConflictsSoft) {
  const DenseRun r = RunDense(CollisionSystem::kSoft, 10, 1000, 60);
  EXPECT_GT(r.goals, 1000);
}

TEST(Pibt, NoConflictsPriority) {
  const DenseRun r = RunDense(CollisionSystem::kPriority, 10, 1000, 60);
  EXPECT_GT(r.goals, 500);
}

TEST(Pibt, NoConflictsBlockBoth) {
  const DenseRun r = RunDense(CollisionSystem::kBlockBoth, 10, 1000, 40);
  EXPECT_GT(r.moves, 0);
}

// Priority inheritance: an agent whose goal lies behind another in a corridor pushes it along
// instead of waiting for it (the shortest-path baseline would stay put).
TEST(Pibt, PushesAgentOutOfTheWay) {
  const Grid grid = Grid::FromString("....\n");
  EnvConfig config;
  config.agents_xy = {{0, 0}, {0, 1}};
  config.targets_xy = {{{0, 3}}, {{0, 1}}};
  config.collision_system = CollisionSystem::kSoft;
  config.on_target = OnTarget::kNothing;
  config.max_episode_steps = 10;
  Environment env(grid, config);
  EnvBuffers buffers(2, env.obs_radius());
  env.Reset(buffers.view());
  PibtPolicy pibt;
  pibt.Reset(0);
  PolicyView view;
  std::vector<int32_t> actions(2);
  pibt.Act(view.Read(env), actions);
  EXPECT_EQ(actions[0], 4);  // right, into the cell agent 1 vacates
  EXPECT_EQ(actions[1], 4);
  env.Step(actions, buffers.view());
  EXPECT_EQ(env.position(0), (Pos{0, 1}));
  EXPECT_EQ(env.position(1), (Pos{0, 2}));
}

// CS-PIBT preferences: an agent with a free way takes its most preferred move even away from
// its goal, and the plans stay free of vertex and swap conflicts on dense maps.
// A lifelong episode on a random map, reset, with a PIBT planner.
struct LifelongRig {
  LifelongRig(int size, double density, uint64_t map_seed, int agents, int steps, uint64_t seed)
      : grid(GenerateRandomMap({size, size, density}, map_seed)),
        env(grid, Config(agents, steps, seed)),
        buffers(env.num_agents(), env.obs_radius()),
        pibt(seed) {
    env.Reset(buffers.view());
    pibt.Reset(seed);
  }
  static EnvConfig Config(int agents, int steps, uint64_t seed) {
    EnvConfig c;
    c.num_agents = agents;
    c.on_target = OnTarget::kRestart;
    c.max_episode_steps = steps;
    c.seed = seed;
    return c;
  }
  Grid grid;
  Environment env;
  EnvBuffers buffers;
  PibtPolicy pibt;
  PolicyView view;
};

TEST(Pibt, PreferencesOrderTheMoves) {
  LifelongRig rig(16, 0.3, 7, 24, 200, 3);
  const Grid& grid = rig.grid;
  Environment& env = rig.env;
  EnvBuffers& buffers = rig.buffers;
  PibtPolicy& pibt = rig.pibt;
  PolicyView& view = rig.view;
  util::Rng rng(5);
  std::vector<int32_t> actions(24);
  std::vector<float> scores(24 * kNumActions);
  int64_t followed = 0, free_choices = 0;
  for (int t = 0; t < 200; ++t) {
    for (auto& x : scores) x = float(rng.Below(1000));
    const auto before = env.positions();
    pibt.SetPreferences(scores, kNumActions);
    pibt.Act(view.Read(env), actions);
    const std::vector<int32_t> planned = pibt.planned();
    EXPECT_EQ(std::set<int32_t>(planned.begin(), planned.end()).size(), planned.size());
    for (int i = 0; i < 24; ++i) {
      // The agent's best-scored move that the map allows.
      int best = -1;
      for (int a = 0; a < kNumActions; ++a) {
        if (!grid.IsFree(Move(before[size_t(i)], a))) continue;
        if (best < 0 ||
            scores[size_t(i * kNumActions + a)] > scores[size_t(i * kNumActions + best)])
          best = a;
      }
      const int32_t cell = grid.Index(Move(before[size_t(i)], best));
      bool contested = false;  // another agent stands there or planned it
      for (int j = 0; j < 24; ++j)
        contested |=
            j != i && (grid.Index(before[size_t(j)]) == cell || planned[size_t(j)] == cell);
      if (contested) continue;
      ++free_choices;
      followed += planned[size_t(i)] == cell;
    }
    env.Step(actions, buffers.view());
    for (int i = 0; i < 24; ++i) EXPECT_EQ(grid.Index(env.position(i)), planned[size_t(i)]);
  }
  ASSERT_GT(free_choices, 1000);
  EXPECT_EQ(followed, free_choices);  // uncontested: always the preferred move
}

// Preferences are for one Act: every agent told to stay stays, and the next Act, without
// them, moves the agents towards their goals again.
TEST(Pibt, PreferencesLastOneStep) {
  LifelongRig rig(12, 0.2, 9, 8, 50, 4);
  Environment& env = rig.env;
  EnvBuffers& buffers = rig.buffers;
  PibtPolicy& pibt = rig.pibt;
  PolicyView& view = rig.view;
  std::vector<int32_t> actions(8);
  std::vector<float> stay(8 * kNumActions, 0.0f);
  for (int i = 0; i < 8; ++i) stay[size_t(i * kNumActions)] = 1.0f;  // action 0: stay
  pibt.SetPreferences(stay, kNumActions);
  pibt.Act(view.Read(env), actions);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(actions[size_t(i)], 0) << i;
  env.Step(actions, buffers.view());
  pibt.Act(view.Read(env), actions);
  EXPECT_GT(std::count_if(actions.begin(), actions.end(), [](int32_t a) { return a != 0; }), 0);
  EXPECT_THROW(pibt.SetPreferences(std::vector<float>(8 * 4), 4), std::exception);
}

}  // namespace
}  // namespace srmt::env

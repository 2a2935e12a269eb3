// PIBT: plans free of vertex and swap conflicts that every collision system executes as planned,
// over 10^4 steps on dense random maps; and it keeps agents reaching goals.
#include "env_server/env/pibt.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace srmt::env

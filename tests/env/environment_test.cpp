// Episode mechanics: the on_target modes, goal sequences, lifelong sampling, truncation,
// metrics, placement and determinism.
#include <gtest/gtest.h>

#include <set>

#include "env_server/env/placement.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/map/components.hpp"
#include "env_test_util.hpp"

namespace srmt::env {
namespace {

using testing::Config;
using testing::Episode;

constexpr int kStay = 0, kUp = 1, kDown = 2, kLeft = 3, kRight = 4;

TEST(OnTargetFinish, RewardOnceThenInactiveAndNotBlocking) {
  Episode ep("....\n....", Config({{0, 0}, {0, 3}}, {{0, 1}, {0, 0}}, CollisionSystem::kPriority,
                                  OnTarget::kFinish, 1));
  ep.Step({kRight, kLeft});
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{1.0f, 0.0f}));
  EXPECT_EQ(ep.buffers.terminated, (std::vector<uint8_t>{1, 0}));
  EXPECT_EQ(ep.buffers.active, (std::vector<uint8_t>{0, 1}));
  EXPECT_FALSE(ep.env.done());
  // Agent 1 walks through the finished agent's cell.
  ep.Step({kStay, kLeft});
  EXPECT_EQ(ep.env.position(1), (Pos{0, 1}));
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{0.0f, 0.0f}));
  EXPECT_EQ(ep.buffers.terminated, (std::vector<uint8_t>{1, 0}));
  ep.Step({kStay, kLeft});
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{0.0f, 1.0f}));
  EXPECT_EQ(ep.buffers.terminated, (std::vector<uint8_t>{1, 1}));
  EXPECT_TRUE(ep.env.done());
  const rollout::EpisodeMetrics& m = ep.env.metrics();
  EXPECT_TRUE(m.final);
  EXPECT_DOUBLE_EQ(m.isr, 1.0);
  EXPECT_DOUBLE_EQ(m.csr, 1.0);
  EXPECT_EQ(m.soc, 1 + 3);
  EXPECT_EQ(m.makespan, 3);
  EXPECT_DOUBLE_EQ(m.ep_length, (0 + 2) / 2.0 + 1);
  EXPECT_THROW(ep.Step({kStay, kStay}), std::logic_error);
}

TEST(OnTargetNothing, RewardOnlyWhenAllStandOnGoals) {
  Episode ep("....\n....", Config({{0, 0}, {1, 3}}, {{0, 1}, {1, 1}}, CollisionSystem::kPriority,
                                  OnTarget::kNothing, 1));
  ep.Step({kRight, kLeft});  // agent 0 on goal, agent 1 not yet
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{0.0f, 0.0f}));
  EXPECT_EQ(ep.buffers.terminated, (std::vector<uint8_t>{0, 0}));
  EXPECT_EQ(ep.buffers.active, (std::vector<uint8_t>{1, 1}));
  ep.Step({kLeft, kLeft});  // agent 0 leaves its goal, agent 1 arrives
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{0.0f, 0.0f}));
  ep.Step({kRight, kStay});  // both on goals
  EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{1.0f, 1.0f}));
  EXPECT_EQ(ep.buffers.terminated, (std::vector<uint8_t>{1, 1}));
  EXPECT_TRUE(ep.env.done());
  const rollout::EpisodeMetrics& m = ep.env.metrics();
  EXPECT_DOUBLE_EQ(m.isr, 1.0);
  EXPECT_DOUBLE_EQ(m.csr, 1.0);
  // Agent 0 last arrived on step 3, agent 1 on step 2 (and stayed).
  EXPECT_EQ(m.soc, 3 + 2);
  EXPECT_EQ(m.makespan, 3);
}

TEST(OnTargetNothing, ThroughputCountsArrivalsNotStepsOnGoal) {
  // Agent 1 stays away from its goal so that the episode runs to truncation.
  EnvConfig c =
      Config({{0, 0}, {1, 3}}, {{0, 1}, {1, 0}}, CollisionSystem::kPriority, OnTarget::kNothing, 1);
  c.max_episode_steps = 6;
  Episode ep("....\n....", c);
  ep.Step({kRight, kStay});  // agent 0 arrives
  ep.Step({kStay, kStay});   // stays: the same arrival
  ep.Step({kRight, kStay});  // leaves
  ep.Step({kLeft, kStay});   // arrives again
  ep.Step({kStay, kStay});
  ep.Step({kStay, kStay});
  ASSERT_TRUE(ep.env.done());
  EXPECT_EQ(ep.env.metrics().goals_reached, 2);
  EXPECT_DOUBLE_EQ(ep.env.metrics().avg_throughput, 2.0 / 6);
  EXPECT_DOUBLE_EQ(ep.env.metrics().isr, 0.5);
}

TEST(OnTargetNothing, TruncationAndPartialSuccess) {
  EnvConfig c =
      Config({{0, 0}, {1, 3}}, {{0, 1}, {1, 0}}, CollisionSystem::kPriority, OnTarget::kNothing, 1);
  c.max_episode_steps = 3;
  Episode ep("....\n....", c);
  ep.Step({kRight, kStay});
  ep.Step({kStay, kStay});
  EXPECT_EQ(ep.buffers.truncated, (std::vector<uint8_t>{0, 0}));
  ep.Step({kStay, kStay});
  EXPECT_EQ(ep.buffers.truncated, (std::vector<uint8_t>{1, 1}));
  EXPECT_TRUE(ep.env.done());
  const rollout::EpisodeMetrics& m = ep.env.metrics();
  EXPECT_DOUBLE_EQ(m.isr, 0.5);
  EXPECT_DOUBLE_EQ(m.csr, 0.0);
  EXPECT_EQ(m.soc, 1 + 3);  // agent 1 never arrived: charged the full episode
  EXPECT_EQ(m.makespan, 3);
}

TEST(OnTargetFinish, PartialSuccessMetrics) {
  EnvConfig c =
      Config({{0, 0}, {1, 3}}, {{0, 2}, {1, 0}}, CollisionSystem::kPriority, OnTarget::kFinish, 1);
  c.max_episode_steps = 5;
  Episode ep("....\n....", c);
  for (int t = 0; t < 5; ++t) ep.Step({kRight, kStay});
  EXPECT_TRUE(ep.env.done());
  const rollout::EpisodeMetrics& m = ep.env.metrics();
  EXPECT_DOUBLE_EQ(m.isr, 0.5);
  EXPECT_DOUBLE_EQ(m.csr, 0.0);
  EXPECT_EQ(m.soc, 2 + 5);
  EXPECT_EQ(m.makespan, 5);
  EXPECT_DOUBLE_EQ(m.ep_length, (1 + 4) / 2.0 + 1);
  EXPECT_EQ(m.goals_reached, 1);
}

TEST(OnTargetRestart, GoalSequencesCycle) {
  EnvConfig c;
  c.agents_xy = {{0, 0}};
  c.targets_xy = {{{0, 1}, {0, 3}}};
  c.on_target = OnTarget::kRestart;
  c.obs_radius = 1;
  c.max_episode_steps = 10;
  Episode ep("....", c);
  EXPECT_EQ(ep.env.target(0), (Pos{0, 1}));
  ep.Step({kRight});
  EXPECT_EQ(ep.buffers.rewards[0], 1.0f);
  EXPECT_EQ(ep.buffers.terminated[0], 0);
  EXPECT_EQ(ep.env.target(0), (Pos{0, 3}));
  ep.Step({kRight});
  EXPECT_EQ(ep.buffers.rewards[0], 0.0f);
  ep.Step({kRight});
  EXPECT_EQ(ep.buffers.rewards[0], 1.0f);
  EXPECT_EQ(ep.env.target(0), (Pos{0, 1}));  // used up: back to the first goal
  for (int t = 3; t < 10; ++t) ep.Step({kStay});
  EXPECT_TRUE(ep.env.done());
  EXPECT_EQ(ep.buffers.truncated[0], 1);
  EXPECT_EQ(ep.env.metrics().goals_reached, 2);
  EXPECT_DOUBLE_EQ(ep.env.metrics().avg_throughput, 2.0 / 10);
}

TEST(OnTargetRestart, SampledGoalsStayInTheComponentAndLeaveTheCell) {
  // Two components: the left 2x3 room and the right 2x3 room.
  const std::string map = "...#...\n...#...";
  EnvConfig c =
      Config({{0, 0}, {1, 6}}, {{0, 1}, {1, 5}}, CollisionSystem::kSoft, OnTarget::kRestart, 1);
  c.max_episode_steps = 400;
  c.seed = 7;
  Episode ep(map, c);
  ShortestPathPolicy policy;
  const Grid& grid = ep.env.grid();
  std::vector<int32_t> actions(2);
  int arrivals = 0;
  std::set<Pos> seen_left;
  while (!ep.env.done()) {
    const auto pos = ep.env.positions();
    const auto tgt = ep.env.targets();
    policy.Act({grid, pos, tgt, ep.buffers.active}, actions);
    ep.Step(actions);
    for (int i = 0; i < 2; ++i) {
      if (ep.buffers.rewards[size_t(i)] == 1.0f) {
        ++arrivals;
        EXPECT_NE(ep.env.target(i), ep.env.position(i));
      }
      EXPECT_EQ(ep.env.target(i).c < 3, i == 0) << "agent " << i;
    }
    seen_left.insert(ep.env.target(0));
  }
  EXPECT_GT(arrivals, 50);
  EXPECT_EQ(seen_left.size(), 6u);  // every cell of the room is drawn eventually
}

TEST(Determinism, SameSeedSameEpisodeOtherSeedOtherPlacement) {
  const std::string map = "......\n.#..#.\n......\n..##..\n......";
  EnvConfig c;
  c.num_agents = 5;
  c.collision_system = CollisionSystem::kSoft;
  c.on_target = OnTarget::kRestart;
  c.observation_type = ObservationType::kSrmt;
  c.seed = 11;
  auto run = [&](uint64_t seed) {
    EnvConfig cs = c;
    cs.seed = seed;
    Episode ep(map, cs);
    RandomPolicy policy(99);
    std::vector<int32_t> actions(5);
    std::vector<float> trace = ep.buffers.observations;
    while (!ep.env.done()) {
      const auto pos = ep.env.positions();
      const auto tgt = ep.env.targets();
      policy.Act({ep.env.grid(), pos, tgt, ep.buffers.active}, actions);
      ep.Step(actions);
      trace.insert(trace.end(), ep.buffers.observations.begin(), ep.buffers.observations.end());
      trace.insert(trace.end(), ep.buffers.rewards.begin(), ep.buffers.rewards.end());
    }
    return trace;
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(Placement, DistinctCellsPairedWithinComponents) {
  const Grid grid = Grid::FromString("..#....\n..#....\n###.##.\n.......");
  const Components comps(grid);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Placement p = GeneratePlacement(grid, comps, 6, seed);
    ASSERT_EQ(p.starts.size(), 6u);
    ASSERT_EQ(p.targets.size(), 6u);
    std::set<Pos> cells;
    for (size_t i = 0; i < 6; ++i) {
      EXPECT_TRUE(cells.insert(p.starts[i]).second);
      EXPECT_TRUE(cells.insert(p.targets[i]).second);
      EXPECT_TRUE(comps.Connected(p.starts[i], p.targets[i]));
    }
    const Placement again = GeneratePlacement(grid, comps, 6, seed);
    EXPECT_EQ(again.starts, p.starts);
    EXPECT_EQ(again.targets, p.targets);
  }
  // 4 free cells in the top-left room, 16 elsewhere: 10 pairs cannot fit.
  EXPECT_THROW(GeneratePlacement(grid, comps, 11, 0), std::invalid_argument);
}

TEST(Environment, GeneratedEpisodeUsesSeededPlacement) {
  EnvConfig c;
  c.num_agents = 3;
  c.seed = 5;
  Environment env(Grid::FromString("....\n.#..\n...."), c);
  EnvBuffers b(3, c.obs_radius);
  env.Reset(b.view());
  const auto first = env.positions();
  env.Reset(6, b.view());
  const auto other = env.positions();
  env.Reset(5, b.view());
  EXPECT_EQ(env.positions(), first);
  EXPECT_EQ(env.episode_seed(), 5u);
  EXPECT_NE(first, other);  // distinct with overwhelming likelihood for this map and seeds
}

}  // namespace
}  // namespace srmt::env

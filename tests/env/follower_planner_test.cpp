// Follower's planner: cost maps equal hand-computed ones on small maps; dynamic counts steer the
// path and reset on a new goal; the policy follows its path.
#include "env_server/env/follower_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "env_server/env/environment.hpp"

namespace srmt::env {
namespace {

// a b c
// # d #
const char* kTee = "...\n#.#\n";

TEST(PenaltyMap, TeeByHand) {
  const Grid grid = Grid::FromString(kTee);
  const PenaltyMap p(grid);
  // Mean BFS distance to the other reachable cells: a (1+2+2)/3, b (1+1+1)/3, c as a, d as a.
  EXPECT_DOUBLE_EQ(p.mean_distances()[0], 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.mean_distances()[1], 1.0);
  EXPECT_DOUBLE_EQ(p.mean_distances()[4], 5.0 / 3.0);
  // Penalty = max mean / own mean: the junction b costs 5/3, the ends 1, obstacles 0.
  EXPECT_FLOAT_EQ(p.At(Pos{0, 0}), 1.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 1}), 5.0f / 3.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 2}), 1.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{1, 1}), 1.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{1, 0}), 0.0f);
}

TEST(PenaltyMap, CorridorAndIsolatedCell) {
  // A 4-cell corridor and a lone cell: means 2, 4/3, 4/3, 2; the lone cell reaches nothing.
  const Grid grid = Grid::FromString("....#.\n");
  const PenaltyMap p(grid);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 0}), 1.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 1}), 1.5f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 2}), 1.5f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 3}), 1.0f);
  EXPECT_FLOAT_EQ(p.At(Pos{0, 5}), 1.0f);
}

TEST(FollowerPlanner, HeuristicAndPathByHand) {
  const Grid grid = Grid::FromString(kTee);
  auto penalties = std::make_shared<const PenaltyMap>(grid);
  FollowerPlanner planner(grid, penalties, {});
  const int32_t seen[] = {2};  // another agent at c
  planner.Update(grid, Pos{0, 0}, Pos{1, 1}, seen);
  // h from the goal d: h(b) = pen(b), h(a) = h(c) = pen(b) + pen(a) (own penalty counted, the
  // goal's not, as Follower's update_h_values).
  const auto& h = planner.heuristic();
  EXPECT_FLOAT_EQ(h[4], 0.0f);
  EXPECT_FLOAT_EQ(h[1], 5.0f / 3.0f);
  EXPECT_FLOAT_EQ(h[0], 8.0f / 3.0f);
  EXPECT_FLOAT_EQ(h[2], 8.0f / 3.0f);
  EXPECT_FLOAT_EQ(planner.occupations()[2], 1.0f);
  EXPECT_FLOAT_EQ(planner.occupations()[0], 0.0f);
  EXPECT_FLOAT_EQ(planner.StepCost(2), 2.0f);  // penalty 1 + one sighting
  EXPECT_EQ(planner.path(), (std::vector<int32_t>{0, 1, 4}));
  EXPECT_EQ(planner.next_cell(), 1);
}

TEST(FollowerPlanner, DynamicCostsSteerAndResetOnNewGoal) {
  // A ring of 8 cells; from the top-left corner to the bottom-right two routes cost the same.
  const Grid grid = Grid::FromString("...\n.#.\n...\n");
  FollowerPlannerOptions no_static;
  no_static.static_cost = false;
  FollowerPlanner planner(grid, nullptr, no_static);
  const int32_t right_of_start[] = {1};
  planner.Update(grid, Pos{0, 0}, Pos{2, 2}, right_of_start);
  EXPECT_EQ(planner.next_cell(), 3) << "goes down, away from the agent seen at (0,1)";
  EXPECT_EQ(planner.path().size(), 5u);
  // Two sightings below outweigh one to the right.
  const int32_t below[] = {3};
  planner.Update(grid, Pos{0, 0}, Pos{2, 2}, below);
  planner.Update(grid, Pos{0, 0}, Pos{2, 2}, below);
  EXPECT_FLOAT_EQ(planner.occupations()[3], 2.0f);
  EXPECT_EQ(planner.next_cell(), 1);
  // A new goal clears the counts before this step's sightings are added.
  planner.Update(grid, Pos{0, 0}, Pos{2, 0}, right_of_start);
  EXPECT_FLOAT_EQ(planner.occupations()[3], 0.0f);
  EXPECT_FLOAT_EQ(planner.occupations()[1], 1.0f);
  EXPECT_EQ(planner.next_cell(), 3);
  // Without the reset the counts stay.
  FollowerPlannerOptions keep = no_static;
  keep.reset_dynamic_cost = false;
  FollowerPlanner kept(grid, nullptr, keep);
  kept.Update(grid, Pos{0, 0}, Pos{2, 2}, below);
  kept.Update(grid, Pos{0, 0}, Pos{2, 0}, right_of_start);
  EXPECT_FLOAT_EQ(kept.occupations()[3], 1.0f);
}

TEST(FollowerPlanner, NoPathWhenUnreachableOrOnGoal) {
  const Grid grid = Grid::FromString("..#.\n");
  FollowerPlanner planner(grid, std::make_shared<const PenaltyMap>(grid), {});
  planner.Update(grid, Pos{0, 0}, Pos{0, 3}, {});
  EXPECT_TRUE(planner.path().empty());
  EXPECT_EQ(planner.next_cell(), -1);
  planner.Update(grid, Pos{0, 0}, Pos{0, 1}, {});
  EXPECT_EQ(planner.next_cell(), 1);
  planner.Update(grid, Pos{0, 1}, Pos{0, 1}, {});  // on the goal: the previous path stays
  EXPECT_EQ(planner.next_cell(), 1);
}

TEST(FollowerPlanner, SeenAgentsWithinRadiusOnly) {
  const Grid grid(7, 7);
  std::vector<int32_t> occupant(49, -1);
  occupant[size_t(grid.Index({3, 3}))] = 0;  // self
  occupant[size_t(grid.Index({1, 5}))] = 1;  // Chebyshev 2
  occupant[size_t(grid.Index({0, 3}))] = 2;  // Chebyshev 3
  std::vector<int32_t> seen;
  SeenAgents(grid, occupant, {3, 3}, 0, 2, seen);
  EXPECT_EQ(seen, (std::vector<int32_t>{grid.Index({1, 5})}));
  SeenAgents(grid, occupant, {3, 3}, 0, 3, seen);
  EXPECT_EQ(seen.size(), 2u);
}

TEST(FollowerPlannerPolicy, WalksItsPathToTheGoal) {
  const Grid grid = Grid::FromString(".....\n.###.\n.....\n");
  EnvConfig config;
  config.agents_xy = {{0, 0}};
  config.targets_xy = {{{2, 4}}};
  config.on_target = OnTarget::kNothing;
  config.max_episode_steps = 20;
  Environment env(grid, config);
  EnvBuffers buffers(1, env.obs_radius());
  env.Reset(buffers.view());
  FollowerPlannerPolicy policy(1);
  policy.Reset(1);
  PolicyView view;
  std::vector<int32_t> actions(1);
  int steps = 0;
  while (env.position(0) != Pos{2, 4} && steps < 20) {
    policy.Act(view.Read(env), actions);
    env.Step(actions, buffers.view());
    ++steps;
  }
  EXPECT_EQ(steps, 6);  // a shortest path
}

}  // namespace
}  // namespace srmt::env

namespace srmt::env {
namespace {

// SRMT-FlwrPlan: the observation's path channel is the Follower planner's path and the path
// reward is paid for reaching the previous step's next path cell.
TEST(FlwrPlan, PathChannelAndRewardFollowThePlanner) {
  const Grid grid = Grid::FromString("....\n.#..\n....\n....\n");
  EnvConfig config;
  config.agents_xy = {{0, 0}, {3, 3}};
  config.targets_xy = {{{2, 2}}, {{3, 0}}};
  config.on_target = OnTarget::kRestart;
  config.collision_system = CollisionSystem::kSoft;
  config.observation_type = ObservationType::kSrmt;
  config.reward_type = RewardType::kLifelongPath;
  config.path_planner = PathPlanner::kFollower;
  config.obs_radius = 2;
  config.max_episode_steps = 16;
  Environment env(grid, config);
  EnvBuffers buffers(2, 2);
  env.Reset(buffers.view());
  const auto path = env.follower_planner(0).path();
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), grid.Index({0, 0}));
  EXPECT_EQ(path.back(), grid.Index({2, 2}));
  const int m = 5;
  const auto obs = buffers.obs(0);
  int drawn = 0;
  for (int wr = 0; wr < m; ++wr) {
    for (int wc = 0; wc < m; ++wc) {
      const Pos q{wr - 2, wc - 2};  // agent 0 at (0,0) sits at window (2,2)
      const bool on_path =
          grid.InBounds(q) && std::find(path.begin(), path.end(), grid.Index(q)) != path.end();
      drawn += on_path;
      EXPECT_EQ(obs[size_t(wr) * m + size_t(wc)] == 1.0f, on_path) << wr << "," << wc;
    }
  }
  EXPECT_EQ(drawn, int(path.size()));  // the whole path lies within the window here
  // Stepping onto the next cell pays the path reward; agent 1 stays.
  std::vector<int32_t> actions = {ActionBetween({0, 0}, grid.At(path[1])), 0};
  env.Step(actions, buffers.view());
  EXPECT_FLOAT_EQ(buffers.rewards[0], 0.01f);
  EXPECT_FLOAT_EQ(buffers.rewards[1], 0.0f);
  // Stepping back off the path does not.
  const int32_t next = env.follower_planner(0).next_cell();
  ASSERT_GE(next, 0);
  int away = 0;
  for (int a = 1; a < kNumActions; ++a) {
    const Pos q = Move(env.position(0), a);
    if (grid.IsFree(q) && grid.Index(q) != next) away = a;
  }
  actions = {away, 0};
  env.Step(actions, buffers.view());
  EXPECT_FLOAT_EQ(buffers.rewards[0], 0.0f);
}

}  // namespace
}  // namespace srmt::env

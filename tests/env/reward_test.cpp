// Every reward variant on hand-made moves: toward the goal, away, blocked, staying, arriving.
#include <gtest/gtest.h>

#include "env_test_util.hpp"

namespace srmt::env {
namespace {

using testing::Config;
using testing::Episode;

constexpr int kStay = 0, kUp = 1, kLeft = 3, kRight = 4;

// One agent at (0,1) with its goal at (0,3) on a 2x5 map with a wall at (1,1); the second agent
// sits at (1,4) on its own goal so the episode (nothing) does not end. Returns agent 0's reward
// after one step with `action`.
float RewardOf(RewardType type, int action) {
  EnvConfig c =
      Config({{0, 1}, {1, 4}}, {{0, 3}, {1, 4}}, CollisionSystem::kPriority, OnTarget::kNothing, 1);
  c.reward_type = type;
  Episode ep(".....\n.#...", c);
  ep.Step({action, kStay});
  return ep.buffers.rewards[0];
}

TEST(Rewards, Sparse) {
  EXPECT_EQ(RewardOf(RewardType::kSparse, kRight), 0.0f);
  EXPECT_EQ(RewardOf(RewardType::kSparse, kLeft), 0.0f);
}

TEST(Rewards, Dense) {
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDense, kRight), -0.01f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDense, kStay), -0.01f);
}

TEST(Rewards, DirectionalPaysForTheNextPathCell) {
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectional, kRight), 0.005f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectional, kLeft), 0.0f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectional, kStay), 0.0f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectional, kUp), 0.0f);  // into the ring: no move
}

TEST(Rewards, DirectionalNegative) {
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectionalNegative, kRight), -0.005f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectionalNegative, kLeft), -0.01f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kDirectionalNegative, kStay), -0.01f);
}

TEST(Rewards, MovingNegativeChargesTheRequestedAction) {
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kMovingNegative, kRight), -0.01f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kMovingNegative, kUp), -0.01f);  // blocked, still a move
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kMovingNegative, kStay), -0.005f);
}

TEST(Rewards, LifelongPath) {
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kLifelongPath, kRight), 0.01f);
  EXPECT_FLOAT_EQ(RewardOf(RewardType::kLifelongPath, kLeft), 0.0f);
}

TEST(Rewards, GoalRewardReplacesShapingAndStayingOnTheGoalFollowsThePath) {
  for (RewardType type : {RewardType::kDense, RewardType::kDirectionalNegative,
                          RewardType::kMovingNegative, RewardType::kLifelongPath}) {
    EnvConfig c = Config({{0, 0}, {1, 3}}, {{0, 1}, {1, 3}}, CollisionSystem::kPriority,
                         OnTarget::kFinish, 1);
    c.reward_type = type;
    Episode ep("....\n....", c);
    ep.Step({kRight, kStay});
    // Both arrive (agent 1 stood on its goal from the start): +1, no shaping.
    EXPECT_EQ(ep.buffers.rewards, (std::vector<float>{1.0f, 1.0f})) << ToString(type);
  }
  // Under nothing, an agent waiting on its goal counts as following its path.
  EnvConfig c =
      Config({{0, 0}, {1, 3}}, {{0, 0}, {1, 0}}, CollisionSystem::kPriority, OnTarget::kNothing, 1);
  c.reward_type = RewardType::kDirectionalNegative;
  Episode ep("....\n....", c);
  ep.Step({kStay, kLeft});
  EXPECT_FLOAT_EQ(ep.buffers.rewards[0], -0.005f);
  EXPECT_FLOAT_EQ(ep.buffers.rewards[1], -0.005f);
}

TEST(Rewards, FinishedAgentsGetNothing) {
  EnvConfig c =
      Config({{0, 0}, {1, 3}}, {{0, 1}, {1, 0}}, CollisionSystem::kPriority, OnTarget::kFinish, 1);
  c.reward_type = RewardType::kDense;
  Episode ep("....\n....", c);
  ep.Step({kRight, kLeft});
  ep.Step({kStay, kLeft});
  EXPECT_EQ(ep.buffers.rewards[0], 0.0f);
  EXPECT_FLOAT_EQ(ep.buffers.rewards[1], -0.01f);
}

TEST(Rewards, RestartJudgesAgainstTheGoalBeforeTheStep) {
  EnvConfig c;
  c.agents_xy = {{0, 0}};
  c.targets_xy = {{{0, 2}, {0, 0}}};
  c.on_target = OnTarget::kRestart;
  c.obs_radius = 1;
  c.reward_type = RewardType::kLifelongPath;
  Episode ep("...", c);
  ep.Step({kRight});
  EXPECT_FLOAT_EQ(ep.buffers.rewards[0], 0.01f);
  ep.Step({kRight});
  EXPECT_EQ(ep.buffers.rewards[0], 1.0f);
  ep.Step({kLeft});  // now heading back to (0,0)
  EXPECT_FLOAT_EQ(ep.buffers.rewards[0], 0.01f);
}

}  // namespace
}  // namespace srmt::env

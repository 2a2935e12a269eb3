// Every class of bad input is rejected with std::invalid_argument naming the key and value.
#include <gtest/gtest.h>

#include <string>

#include "env_test_util.hpp"

namespace srmt::env {
namespace {

using testing::Config;

// Runs `f` and returns the message of the std::invalid_argument it throws ("" if none).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const Grid kGrid = Grid::FromString("...#\n...#\n####\n....");

EnvConfig Good() { return Config({{0, 0}, {1, 1}}, {{0, 2}, {1, 0}}); }

TEST(Config, UnknownEnumStringsNameKeyAndValue) {
  EXPECT_NE(ErrorOf([] { ParseCollisionSystem("bounce"); }).find("collision_system 'bounce'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseOnTarget("vanish"); }).find("on_target 'vanish'"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseObservationType("rgb"); }).find("observation_type 'rgb'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseRewardType("huge"); }).find("reward_type 'huge'"), std::string::npos);
  EXPECT_EQ(ParseCollisionSystem("block_both"), CollisionSystem::kBlockBoth);
  EXPECT_EQ(ParseOnTarget("restart"), OnTarget::kRestart);
  EXPECT_EQ(ParseRewardType("directional_negative"), RewardType::kDirectionalNegative);
  EXPECT_EQ(ToString(RewardType::kLifelongPath), "lifelong_path");
}

TEST(Config, GoodConfigPasses) {
  EXPECT_EQ(ErrorOf([] { Good().Validate(kGrid); }), "");
}

TEST(Config, RadiusAndSteps) {
  EnvConfig c = Good();
  c.obs_radius = 0;
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("obs_radius"), std::string::npos);
  c = Good();
  c.max_episode_steps = 0;
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("max_episode_steps"), std::string::npos);
}

TEST(Config, StartsOnObstaclesOutsideOrDuplicated) {
  EnvConfig c = Good();
  c.agents_xy[1] = {0, 3};
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("agents_xy[1] = [0, 3] is on an obstacle"),
            std::string::npos);
  c.agents_xy[1] = {5, 0};
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("agents_xy[1] = [5, 0] is outside"),
            std::string::npos);
  c.agents_xy[1] = {0, 0};
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("duplicates agents_xy[0]"), std::string::npos);
}

TEST(Config, GoalsOnObstaclesOrMiscountedButUnreachableAccepted) {
  EnvConfig c = Good();
  c.targets_xy[0] = {{2, 0}};
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("targets_xy[0] = [2, 0] is on an obstacle"),
            std::string::npos);
  // Goals in another component are legal POGEMA input (the agent never gets there).
  c.targets_xy[0] = {{3, 1}};
  EXPECT_NO_THROW(c.Validate(kGrid));
  c.targets_xy[0] = {{0, 1}, {3, 2}};
  EXPECT_NO_THROW(c.Validate(kGrid));
  c = Good();
  c.targets_xy.pop_back();
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("agents_xy has 2 agents but targets_xy has 1"),
            std::string::npos);
  c = Good();
  c.targets_xy.clear();
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("without targets_xy"), std::string::npos);
  c = Good();
  c.num_agents = 3;
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("num_agents = 3"), std::string::npos);
}

TEST(Config, RestartNeedsRoomForNewGoals) {
  const Grid g = Grid::FromString(".#..");
  EnvConfig c = Config({{0, 0}}, {{0, 0}});
  c.on_target = OnTarget::kRestart;
  EXPECT_NE(ErrorOf([&] { c.Validate(g); }).find("alone in its component"), std::string::npos);
}

TEST(Config, EnvironmentRejectsBadConfigAndBadActions) {
  EnvConfig c = Good();
  c.agents_xy[0] = {2, 2};
  EXPECT_THROW(Environment(kGrid, c), std::invalid_argument);
  Environment env(kGrid, Good());
  EnvBuffers b(2, env.obs_radius());
  EXPECT_THROW(env.Step(std::vector<int32_t>{0, 0}, b.view()), std::logic_error);
  env.Reset(b.view());
  EXPECT_NE(ErrorOf([&] {
              env.Step(std::vector<int32_t>{0, 5}, b.view());
            }).find("actions[1] = 5 is out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              env.Step(std::vector<int32_t>{-1, 0}, b.view());
            }).find("actions[0] = -1"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              env.Step(std::vector<int32_t>{0}, b.view());
            }).find("expected 2 actions, got 1"),
            std::string::npos);
}

TEST(Config, GeneratedPlacementMustFit) {
  EnvConfig c;
  c.num_agents = 3;  // the top-left room holds 3 pairs, the bottom row 2: 5 in all
  EXPECT_EQ(ErrorOf([&] { c.Validate(kGrid); }), "");
  c.num_agents = 5;
  EXPECT_EQ(ErrorOf([&] { c.Validate(kGrid); }), "");
  c.num_agents = 6;
  EXPECT_NE(ErrorOf([&] { c.Validate(kGrid); }).find("num_agents = 6"), std::string::npos);
  c.num_agents = 5;
  Environment env(kGrid, c);
  EnvBuffers b(5, c.obs_radius);
  for (uint64_t seed = 0; seed < 20; ++seed) env.Reset(seed, b.view());  // always fits
}

TEST(Config, NumAgentsInferenceAndTruncation) {
  EnvConfig c = Good();
  EXPECT_EQ(c.ResolvedNumAgents(), 2);
  c.num_agents = 1;  // keeps the first agent (POGEMA)
  Environment env(kGrid, c);
  EXPECT_EQ(env.num_agents(), 1);
  EXPECT_EQ(EnvConfig{}.ResolvedNumAgents(), 1);
}

}  // namespace
}  // namespace srmt::env

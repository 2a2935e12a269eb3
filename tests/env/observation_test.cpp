// Observation contents: POGEMA's default channels, the padding ring, and the SRMT/Follower
// channels (obstacles -1 with the planned path +1, agents, other agents' targets).
#include <gtest/gtest.h>

#include "env_test_util.hpp"

namespace srmt::env {
namespace {

using testing::Config;
using testing::Episode;

// One channel of an agent's window as text rows ('1', '.', '-' for -1, '2' for other values).
std::string Channel(const Episode& ep, int agent, int ch) {
  std::string s;
  const int m = ep.buffers.window;
  for (int r = 0; r < m; ++r) {
    if (r > 0) s += '\n';
    for (int c = 0; c < m; ++c) {
      const float v = ep.Obs(agent, ch, r, c);
      s += v == 0.0f ? '.' : v == 1.0f ? '1' : v == -1.0f ? '-' : '2';
    }
  }
  return s;
}

TEST(DefaultObservation, RingAtOffsetRMinusOneAndFreeBeyond) {
  // 3x3 map, r = 2: the agent in the corner sees free padding, then the ring, then the map.
  Episode ep("...\n.#.\n...",
             Config({{0, 0}}, {{2, 2}}, CollisionSystem::kPriority, OnTarget::kNothing, 2));
  EXPECT_EQ(Channel(ep, 0, 0),
            ".....\n"
            ".1111\n"
            ".1...\n"
            ".1.1.\n"
            ".1...");
}

TEST(DefaultObservation, AgentsIncludeSelfAndTargetIsClamped) {
  Episode ep(".....\n.....\n.....\n.....\n.....",
             Config({{2, 2}, {1, 3}, {4, 4}}, {{0, 0}, {3, 1}, {4, 0}}, CollisionSystem::kPriority,
                    OnTarget::kNothing, 1));
  EXPECT_EQ(Channel(ep, 0, 1), "..1\n.1.\n...");  // self at center, agent 1 up-right
  EXPECT_EQ(Channel(ep, 0, 2), "1..\n...\n...");  // target (0,0): two up-left, clamped
  EXPECT_EQ(Channel(ep, 1, 2), "...\n...\n1..");  // target (3,1): clamped to the corner
  EXPECT_EQ(Channel(ep, 2, 2), "...\n1..\n...");  // target (4,0): same row, far left
  EXPECT_EQ(Channel(ep, 2, 0), "..1\n..1\n111");  // bottom-right corner: the ring
}

TEST(DefaultObservation, TargetInsideWindowIsExactAndOnGoalIsCenter) {
  Episode ep("....\n....\n....", Config({{1, 1}, {0, 0}}, {{2, 2}, {0, 0}},
                                        CollisionSystem::kPriority, OnTarget::kNothing, 1));
  EXPECT_EQ(Channel(ep, 0, 2), "...\n...\n..1");
  EXPECT_EQ(Channel(ep, 1, 2), "...\n.1.\n...");
}

TEST(DefaultObservation, FinishedAgentsDisappearFromOthersViews) {
  Episode ep("....\n....", Config({{0, 0}, {0, 2}}, {{0, 1}, {1, 3}}, CollisionSystem::kPriority,
                                  OnTarget::kFinish, 1));
  EXPECT_EQ(Channel(ep, 1, 1), "...\n.1.\n...");
  ep.Step({4, 0});  // agent 0 reaches (0,1) and finishes
  EXPECT_FALSE(ep.env.is_active(0));
  EXPECT_EQ(Channel(ep, 1, 1), "...\n.1.\n...");  // (0,1) is now left of agent 1: empty
  EXPECT_EQ(Channel(ep, 0, 1), "...\n..1\n...");  // the finished agent does not see itself
  EXPECT_EQ(Channel(ep, 0, 2), "...\n.1.\n...");  // and still stands on its goal
}

EnvConfig Srmt(EnvConfig c) {
  c.observation_type = ObservationType::kSrmt;
  return c;
}

TEST(SrmtObservation, ObstaclesNegativePathPositiveUntilItLeavesTheWindow) {
  // Goal far right: the path runs along row 1; r = 1 shows the own cell and the next one before
  // the path leaves the window. The ring on the left reads -1 like any obstacle.
  Episode ep("......\n......\n......",
             Srmt(Config({{1, 0}}, {{1, 5}}, CollisionSystem::kPriority, OnTarget::kNothing, 1)));
  EXPECT_EQ(Channel(ep, 0, 0), "-..\n-11\n-..");
}

TEST(SrmtObservation, TieBreakPrefersUpThenDownThenLeftThenRight) {
  // From (2,2) to (0,4): up and right both descend; up wins, then up again, then right.
  Episode ep(".....\n.....\n.....\n.....\n.....",
             Srmt(Config({{2, 2}}, {{0, 4}}, CollisionSystem::kPriority, OnTarget::kNothing, 2)));
  EXPECT_EQ(Channel(ep, 0, 0),
            "..111\n"
            "..1..\n"
            "..1..\n"
            ".....\n"
            ".....");
}

TEST(SrmtObservation, PathFollowsTheMapAroundWalls) {
  Episode ep("...\n##.\n...",
             Srmt(Config({{2, 0}}, {{0, 0}}, CollisionSystem::kPriority, OnTarget::kNothing, 2)));
  EXPECT_EQ(Channel(ep, 0, 0),
            ".-111\n"
            ".---1\n"
            ".-111\n"
            ".----\n"
            ".....");
}

TEST(SrmtObservation, NoPathOnTheGoalItself) {
  Episode ep("...\n...", Srmt(Config({{0, 0}, {1, 2}}, {{0, 0}, {0, 2}}, CollisionSystem::kPriority,
                                     OnTarget::kNothing, 1)));
  EXPECT_EQ(Channel(ep, 0, 0), "---\n-..\n-..");
}

TEST(SrmtObservation, NoPathToAGoalInAnotherComponent) {
  // The goal (0,2) is behind a wall the agent cannot pass: POGEMA accepts the scenario; the
  // path channel shows only the obstacles, and stepping (also with the path reward) works.
  for (const auto planner : {PathPlanner::kShortest, PathPlanner::kFollower}) {
    EnvConfig c =
        Srmt(Config({{0, 0}}, {{0, 2}}, CollisionSystem::kPriority, OnTarget::kNothing, 1));
    c.path_planner = planner;
    c.reward_type = RewardType::kDirectional;
    Episode ep(".#.\n.#.", c);
    EXPECT_EQ(Channel(ep, 0, 0), "---\n-.-\n-.-");
    ep.Step({2});
    EXPECT_EQ(Channel(ep, 0, 0), "-.-\n-.-\n---");
  }
}

TEST(SrmtObservation, AgentsIncludeSelfAndTargetsAreOthersOnly) {
  Episode ep(".....\n.....\n.....",
             Srmt(Config({{1, 1}, {1, 2}, {0, 4}}, {{0, 0}, {2, 1}, {0, 0}},
                         CollisionSystem::kPriority, OnTarget::kNothing, 1)));
  EXPECT_EQ(Channel(ep, 0, 1), "...\n.11\n...");
  // Agent 0 sees agent 1's target (2,1) but not (0,0): its own, although agent 2 shares it.
  EXPECT_EQ(Channel(ep, 0, 2), "...\n...\n.1.");
  // Agent 1 sees (2,1)? No: that is its own. It sees nothing else within reach.
  EXPECT_EQ(Channel(ep, 1, 2), "...\n...\n...");
}

TEST(SrmtObservation, FinishedAgentsTargetsStayVisible) {
  // The SRMT code marks all agents' targets, finished or not.
  Episode ep("....\n....", Srmt(Config({{0, 0}, {1, 1}}, {{0, 1}, {1, 3}},
                                       CollisionSystem::kPriority, OnTarget::kFinish, 1)));
  ep.Step({4, 0});
  EXPECT_FALSE(ep.env.is_active(0));
  EXPECT_EQ(Channel(ep, 1, 2), ".1.\n...\n...");
  EXPECT_EQ(Channel(ep, 1, 1), "...\n.1.\n...");
}

}  // namespace
}  // namespace srmt::env

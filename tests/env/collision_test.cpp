// Hand-made cases for each collision system, plus random cases checked against plain
// transcriptions of POGEMA's move_agents and the occupancy invariant.
#include "env_server/env/collision.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <vector>

#include "common/util/rng.hpp"
#include "env_test_util.hpp"

namespace srmt::env {
namespace {

using testing::Config;
using testing::Episode;

constexpr int kStay = 0, kUp = 1, kDown = 2, kLeft = 3, kRight = 4;

std::vector<Pos> RunOneStep(const std::string& map, std::vector<Pos> agents,
                            std::vector<int32_t> actions, CollisionSystem system) {
  // Targets far away so nobody finishes on this step.
  std::vector<Pos> targets(agents.size(), Pos{0, 0});
  const Grid grid = Grid::FromString(map);
  for (size_t i = 0; i < agents.size(); ++i) targets[i] = {grid.rows() - 1, grid.cols() - 1};
  for (size_t i = 0; i < agents.size(); ++i) {
    if (agents[i] == targets[i]) targets[i] = {grid.rows() - 1, 0};
  }
  Episode ep(map, Config(agents, targets, system));
  ep.Step(actions);
  return ep.env.positions();
}

using P = std::vector<Pos>;

TEST(Priority, ContentionLowerIndexWins) {
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 2}}, {kRight, kLeft}, CollisionSystem::kPriority),
            (P{{0, 1}, {0, 2}}));
}

TEST(Priority, FollowingALowerIndexWorksTheOtherWayNot) {
  // Agent 0 leads: it moves first, agent 1 enters the vacated cell.
  EXPECT_EQ(
      RunOneStep("....\n....", {{0, 1}, {0, 0}}, {kRight, kRight}, CollisionSystem::kPriority),
      (P{{0, 2}, {0, 1}}));
  // Agent 1 leads: agent 0 finds the cell still occupied.
  EXPECT_EQ(
      RunOneStep("....\n....", {{0, 0}, {0, 1}}, {kRight, kRight}, CollisionSystem::kPriority),
      (P{{0, 0}, {0, 2}}));
}

TEST(Priority, SwapAndRotatingCycleFail) {
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 1}}, {kRight, kLeft}, CollisionSystem::kPriority),
            (P{{0, 0}, {0, 1}}));
  const P cycle{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_EQ(
      RunOneStep("...\n...\n...", cycle, {kRight, kDown, kLeft, kUp}, CollisionSystem::kPriority),
      cycle);
}

TEST(Priority, ObstaclesAndTheRingBlock) {
  EXPECT_EQ(RunOneStep(".#.\n...", {{0, 0}, {1, 2}}, {kRight, kDown}, CollisionSystem::kPriority),
            (P{{0, 0}, {1, 2}}));
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {1, 2}}, {kUp, kRight}, CollisionSystem::kPriority),
            (P{{0, 0}, {1, 2}}));
}

TEST(BlockBoth, NoFollowingNoContentionNoSwap) {
  EXPECT_EQ(
      RunOneStep("....\n....", {{0, 1}, {0, 0}}, {kRight, kRight}, CollisionSystem::kBlockBoth),
      (P{{0, 2}, {0, 0}}));
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 2}}, {kRight, kLeft}, CollisionSystem::kBlockBoth),
            (P{{0, 0}, {0, 2}}));
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 1}}, {kRight, kLeft}, CollisionSystem::kBlockBoth),
            (P{{0, 0}, {0, 1}}));
  const P cycle{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_EQ(
      RunOneStep("...\n...\n...", cycle, {kRight, kDown, kLeft, kUp}, CollisionSystem::kBlockBoth),
      cycle);
}

TEST(BlockBoth, IndependentMovesAndStaysGoThrough) {
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {1, 2}}, {kRight, kStay}, CollisionSystem::kBlockBoth),
            (P{{0, 1}, {1, 2}}));
}

TEST(Soft, FollowChainKeepsOccupancy) {
  // POGEMA PR #51's reproduction: all three move right and all three stay visible.
  Episode ep(".......\n.......\n.......\n.......\n.......\n.......\n.......",
             Config({{3, 1}, {3, 2}, {3, 3}}, {{0, 0}, {0, 1}, {0, 2}}, CollisionSystem::kSoft,
                    OnTarget::kNothing, 2));
  ep.Step({kRight, kRight, kRight});
  EXPECT_EQ(ep.env.positions(), (P{{3, 2}, {3, 3}, {3, 4}}));
  // Agent 1 (center of its window) sees agent 0 to its left and agent 2 to its right.
  EXPECT_EQ(ep.Obs(1, 1, 2, 1), 1.0f);
  EXPECT_EQ(ep.Obs(1, 1, 2, 2), 1.0f);
  EXPECT_EQ(ep.Obs(1, 1, 2, 3), 1.0f);
  float total = 0;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) total += ep.Obs(1, 1, r, c);
  }
  EXPECT_EQ(total, 3.0f);
}

TEST(Soft, ContentionLowerIndexWinsSwapBothStay) {
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 2}}, {kRight, kLeft}, CollisionSystem::kSoft),
            (P{{0, 1}, {0, 2}}));
  EXPECT_EQ(RunOneStep("...\n...", {{0, 0}, {0, 1}}, {kRight, kLeft}, CollisionSystem::kSoft),
            (P{{0, 0}, {0, 1}}));
}

TEST(Soft, RotatingCycleMoves) {
  EXPECT_EQ(RunOneStep("...\n...\n...", {{0, 0}, {0, 1}, {1, 1}, {1, 0}},
                       {kRight, kDown, kLeft, kUp}, CollisionSystem::kSoft),
            (P{{0, 1}, {1, 1}, {1, 0}, {0, 0}}));
}

TEST(Soft, BlockedHeadRevertsTheWholeChain) {
  EXPECT_EQ(RunOneStep("...#\n....", {{0, 0}, {0, 1}, {0, 2}}, {kRight, kRight, kRight},
                       CollisionSystem::kSoft),
            (P{{0, 0}, {0, 1}, {0, 2}}));
}

TEST(Soft, ContentionLoserCascadesToItsFollower) {
  // 0 and 1 contend for (1,1): 0 wins; 3 follows 1 and is reverted with it; 2 follows 0.
  EXPECT_EQ(RunOneStep("...\n...\n...", {{0, 1}, {1, 0}, {0, 0}, {2, 0}},
                       {kDown, kRight, kRight, kUp}, CollisionSystem::kSoft),
            (P{{1, 1}, {1, 0}, {0, 1}, {2, 0}}));
}

TEST(Soft, SwapRevertCascadesToTheAgentFollowingIntoTheSwap) {
  // 0 and 1 swap (both revert); 2 wanted 1's cell and is sent back too.
  EXPECT_EQ(RunOneStep("....\n....", {{0, 0}, {0, 1}, {0, 2}}, {kRight, kLeft, kLeft},
                       CollisionSystem::kSoft),
            (P{{0, 0}, {0, 1}, {0, 2}}));
}

TEST(BlockBoth, FinishedAgentsDoNotBlock) {
  Episode ep("....\n....", Config({{0, 0}, {0, 2}}, {{0, 1}, {0, 0}}, CollisionSystem::kBlockBoth,
                                  OnTarget::kFinish, 1));
  ep.Step({kRight, kStay});  // agent 0 finishes on (0,1)
  ASSERT_FALSE(ep.env.is_active(0));
  ep.Step({kRight, kLeft});  // agent 1 enters the finished agent's cell
  EXPECT_EQ(ep.env.position(1), (Pos{0, 1}));
}

// ---- Random cases against transcriptions of POGEMA's move_agents (positions as (r, c) on the
// padded map, the padding only matters through obstacles).

struct Oracle {
  const PaddedMap& map;
  std::vector<Pos> pos;
  std::vector<uint8_t> active;
  std::set<Pos> occupied() const {
    std::set<Pos> s;
    for (size_t i = 0; i < pos.size(); ++i) {
      if (active[i]) s.insert(pos[i]);
    }
    return s;
  }
  bool obstacle(Pos p) const { return map.IsObstacle(p.r * map.cols() + p.c); }
  static Pos Target(Pos p, int a) { return Move(p, a); }

  void Priority(const std::vector<int32_t>& actions) {
    for (size_t i = 0; i < pos.size(); ++i) {
      if (!active[i]) continue;
      const Pos t = Target(pos[i], actions[i]);
      if (!obstacle(t) && !occupied().count(t)) pos[i] = t;
    }
  }
  void BlockBoth(const std::vector<int32_t>& actions) {
    std::map<Pos, int> used;  // 1 visited, 2 blocked
    for (size_t i = 0; i < pos.size(); ++i) {
      if (!active[i]) continue;
      const Pos t = Target(pos[i], actions[i]);
      used[t] = used.count(t) ? 2 : 1;
      used[pos[i]] = 2;
    }
    const std::vector<Pos> start = pos;
    for (size_t i = 0; i < pos.size(); ++i) {
      if (!active[i]) continue;
      const Pos t = Target(start[i], actions[i]);
      if (used[t] != 2 && !obstacle(t) && !occupied().count(t)) pos[i] = t;
    }
  }
  void Soft(std::vector<int32_t> actions) {
    std::map<Pos, std::vector<int>> cells;
    std::map<std::pair<Pos, Pos>, std::vector<int>> edges;
    const int n = int(pos.size());
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      const Pos t = Target(pos[i], actions[i]);
      cells[t].push_back(i);
      edges[{pos[i], t}] = {i};
      if (actions[i] != 0) edges[{t, pos[i]}].push_back(i);
    }
    auto remove = [](std::vector<int>& v, int x) { v.erase(std::find(v.begin(), v.end(), x)); };
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      const Pos t = Target(pos[i], actions[i]);
      if (edges[{pos[i], t}].size() > 1) {
        remove(cells[t], i);
        cells[pos[i]].push_back(i);
        actions[i] = 0;
      }
    }
    for (int i = n - 1; i >= 0; --i) {
      if (!active[i]) continue;
      const Pos t = Target(pos[i], actions[i]);
      if (cells[t].size() > 1 || obstacle(t)) {
        int agent = i;
        Pos cell = t;
        while (true) {
          actions[agent] = 0;
          remove(cells[cell], agent);
          const Pos home = pos[agent];
          if (cells.count(home) && !cells[home].empty()) {
            cells[home].push_back(agent);
            agent = cells[home][0];
            cell = home;
          } else {
            cells[home].push_back(agent);
            break;
          }
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      if (active[i]) pos[i] = Target(pos[i], actions[i]);
    }
  }
};

class RandomCollisions : public ::testing::TestWithParam<CollisionSystem> {};

TEST_P(RandomCollisions, MatchPogemaAndKeepOccupancy) {
  const CollisionSystem system = GetParam();
  util::Rng rng(1234);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 3 + int(rng.Below(4)), cols = 3 + int(rng.Below(4));
    std::vector<uint8_t> obst(static_cast<size_t>(rows * cols));
    for (auto& o : obst) o = rng.Below(5) == 0;
    const Grid grid(rows, cols, obst);
    const PaddedMap map(grid, 1 + int(rng.Below(2)));
    std::vector<int> free;
    for (int v = 0; v < grid.size(); ++v) {
      if (!obst[size_t(v)]) free.push_back(v);
    }
    if (free.size() < 2) continue;
    for (size_t i = free.size(); i > 1; --i) std::swap(free[i - 1], free[rng.Below(i)]);
    const int n = 1 + int(rng.Below(std::min<uint64_t>(free.size(), 10)));
    std::vector<int32_t> positions(static_cast<size_t>(n));
    std::vector<uint8_t> active(static_cast<size_t>(n));
    std::vector<float> occupancy(size_t(map.size()), 0.0f);
    Oracle oracle{map, {}, {}};
    for (int i = 0; i < n; ++i) {
      positions[size_t(i)] = map.Pad(grid.At(free[size_t(i)]));
      active[size_t(i)] = rng.Below(6) != 0;
      if (active[size_t(i)]) occupancy[size_t(positions[size_t(i)])] = 1.0f;
      const int p = positions[size_t(i)];
      oracle.pos.push_back({p / map.cols(), p % map.cols()});
    }
    oracle.active = active;
    CollisionResolver resolver(system, map.size(), n);
    for (int step = 0; step < 5; ++step) {
      std::vector<int32_t> actions(static_cast<size_t>(n));
      for (auto& a : actions) a = int32_t(rng.Below(kNumActions));
      resolver.Apply(map, actions, active, positions, occupancy);
      if (system == CollisionSystem::kPriority) oracle.Priority(actions);
      if (system == CollisionSystem::kBlockBoth) oracle.BlockBoth(actions);
      if (system == CollisionSystem::kSoft) oracle.Soft(actions);
      std::set<int> seen;
      for (int i = 0; i < n; ++i) {
        const int p = positions[size_t(i)];
        ASSERT_EQ((Pos{p / map.cols(), p % map.cols()}), oracle.pos[size_t(i)])
            << "trial " << trial << " step " << step << " agent " << i;
        ASSERT_FALSE(map.IsObstacle(p));
        if (active[size_t(i)]) {
          ASSERT_TRUE(seen.insert(p).second) << "two agents on cell " << p;
        }
      }
      for (int c = 0; c < map.size(); ++c) {
        ASSERT_EQ(occupancy[size_t(c)] != 0.0f, seen.count(c) == 1) << "occupancy of cell " << c;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllSystems, RandomCollisions,
                         ::testing::Values(CollisionSystem::kPriority, CollisionSystem::kBlockBoth,
                                           CollisionSystem::kSoft));

}  // namespace
}  // namespace srmt::env

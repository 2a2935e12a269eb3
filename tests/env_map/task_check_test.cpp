// Task validity: hand-made bad tasks, and every generated Bottleneck task.
#include "env_server/map/task_check.hpp"

#include <gtest/gtest.h>

#include "env_server/map/bottleneck.hpp"
#include "tests/env_map/test_util.hpp"

namespace srmt::env {
namespace {

TEST(TaskCheck, ReportsEachProblemClass) {
  const Grid g = Grid::FromString(
      "..#.\n"
      "..#.\n");
  const Components comp(g);
  EXPECT_TRUE(FindTaskProblems(g, comp, {{0, 0}, {1, 1}}, {{{1, 0}}, {{0, 1}, {0, 0}}}).empty());

  auto problems = [&](std::vector<Pos> starts, std::vector<std::vector<Pos>> goals) {
    return FindTaskProblems(g, comp, starts, goals);
  };
  using ::testing::ElementsAre;
  using ::testing::HasSubstr;
  EXPECT_THAT(problems({{0, 2}}, {{{0, 0}}}), ElementsAre(HasSubstr("start (0, 2) is not a free")));
  EXPECT_THAT(problems({{0, 0}}, {{{5, 0}}}),
              ElementsAre(HasSubstr("goal 0 (5, 0) is not a free")));
  EXPECT_THAT(problems({{0, 0}, {0, 0}}, {{{1, 0}}, {{1, 1}}}),
              ElementsAre(HasSubstr("agent 1: start (0, 0) is also agent 0's start")));
  EXPECT_THAT(problems({{0, 0}}, {{{1, 1}, {0, 3}}}),
              ElementsAre(HasSubstr("agent 0: goal 1 (0, 3) is unreachable from start (0, 0)")));
  EXPECT_THAT(problems({{0, 0}}, {{}}), ElementsAre(HasSubstr("agent 0: no goal")));
  EXPECT_THAT(problems({{0, 0}}, {}), ElementsAre(HasSubstr("0 goal lists for 1 agents")));
  EXPECT_THAT(FindTaskProblems(g, Components(Grid(3, 3)), {{0, 0}}, {{{1, 0}}}),
              ElementsAre(HasSubstr("another map")));
  EXPECT_INVALID_ARGUMENT(CheckTask(g, comp, {{0, 0}}, {{{0, 3}}}), "invalid task (1 problems)",
                          "unreachable");
}

TEST(TaskCheck, BottleneckTasksAreValid) {
  for (int L : {1, 3, 30, 1000}) {
    for (uint64_t seed = 0; seed < 20; ++seed) {
      const BottleneckTask t = GenerateBottleneck(L, seed);
      const std::vector<Pos> starts(t.agents_xy.begin(), t.agents_xy.end());
      const std::vector<std::vector<Pos>> goals{{t.targets_xy[0]}, {t.targets_xy[1]}};
      EXPECT_NO_THROW(CheckTask(t.grid, Components(t.grid), starts, goals)) << L << " " << seed;
    }
  }
}

}  // namespace
}  // namespace srmt::env

// Task validity checks.
#include "env_server/map/task_check.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace srmt::env {

std::vector<std::string> FindTaskProblems(const Grid& grid, const Components& components,
                                          const std::vector<Pos>& starts,
                                          const std::vector<std::vector<Pos>>& goals) {
  std::vector<std::string> problems;
  if (components.labels().size() != size_t(grid.size())) {
    problems.push_back("components were computed for another map");
    return problems;
  }
  if (goals.size() != starts.size()) {
    problems.push_back(fmt::format("{} goal lists for {} agents", goals.size(), starts.size()));
  }
  std::vector<int> start_owner(size_t(grid.size()), -1);
  for (size_t a = 0; a < starts.size(); ++a) {
    const Pos s = starts[a];
    if (!grid.IsFree(s)) {
      problems.push_back(fmt::format("agent {}: start ({}, {}) is not a free cell", a, s.r, s.c));
      continue;
    }
    int& owner = start_owner[size_t(grid.Index(s))];
    if (owner >= 0) {
      problems.push_back(
          fmt::format("agent {}: start ({}, {}) is also agent {}'s start", a, s.r, s.c, owner));
    } else {
      owner = int(a);
    }
    if (a >= goals.size()) continue;
    if (goals[a].empty()) problems.push_back(fmt::format("agent {}: no goal", a));
    for (size_t k = 0; k < goals[a].size(); ++k) {
      const Pos g = goals[a][k];
      if (!grid.IsFree(g)) {
        problems.push_back(
            fmt::format("agent {}: goal {} ({}, {}) is not a free cell", a, k, g.r, g.c));
      } else if (!components.Connected(s, g)) {
        problems.push_back(
            fmt::format("agent {}: goal {} ({}, {}) is unreachable from start ({}, {})", a, k, g.r,
                        g.c, s.r, s.c));
      }
    }
  }
  return problems;
}

void CheckTask(const Grid& grid, const Components& components, const std::vector<Pos>& starts,
               const std::vector<std::vector<Pos>>& goals) {
  const std::vector<std::string> problems = FindTaskProblems(grid, components, starts, goals);
  if (problems.empty()) return;
  std::string msg = fmt::format("invalid task ({} problems)", problems.size());
  for (size_t i = 0; i < problems.size() && i < 5; ++i) msg += "; " + problems[i];
  throw std::invalid_argument(msg);
}

}  // namespace srmt::env

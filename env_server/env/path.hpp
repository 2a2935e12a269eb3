// Shortest-path descent along a BFS distance field, with the one fixed tie-break order used by
// the SRMT observation's path channel, the path rewards' neighbour and the shortest-path policy.
#pragma once

#include "env_server/map/distance.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

// Among neighbours one step closer to the goal, the first in this order wins: up, down, left,
// right (POGEMA's action order).
inline constexpr int kPathTieBreak[4] = {1, 2, 3, 4};

// The action that starts a shortest path from `from` to the field's goal: 0 on the goal itself
// or when the goal is unreachable.
inline int FirstPathAction(const Grid& grid, const DistanceField& field, Pos from) {
  const int d = field.At(from);
  if (d <= 0) return 0;
  for (int action : kPathTieBreak) {
    const Pos next = Move(from, action);
    if (grid.InBounds(next) && field.At(next) == d - 1) return action;
  }
  return 0;
}

}  // namespace srmt::env

// Connected components of a grid's free cells (4-connected), for goal sampling and map checks.
// A small BFS labelling kept inside env until the map library's GraphBLAS MapGraph is available.
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

struct Components {
  // Per grid cell (row-major): component id, -1 for obstacles. Ids are numbered in row-major
  // order of each component's first cell, as POGEMA's bfs labels them.
  std::vector<int32_t> label;
  // Per component: its cells (grid indices) in row-major order.
  std::vector<std::vector<int32_t>> cells;

  bool Connected(const Grid& grid, Pos a, Pos b) const {
    return label[grid.Index(a)] >= 0 && label[grid.Index(a)] == label[grid.Index(b)];
  }
};

Components LabelComponents(const Grid& grid);

}  // namespace srmt::env

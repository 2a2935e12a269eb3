// Connected components of a grid's free cells (4-connected), for goal sampling and map checks.
// A small BFS labelling of env's own; the map library's Components/MapGraph can replace it.
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

struct CellComponents {
  // Per grid cell (row-major): component id, -1 for obstacles. Ids are numbered in row-major
  // order of each component's first cell, as POGEMA's bfs labels them.
  std::vector<int32_t> label;
  // Per component: its cells (grid indices) in row-major order.
  std::vector<std::vector<int32_t>> cells;

  bool Connected(const Grid& grid, Pos a, Pos b) const {
    return label[grid.Index(a)] >= 0 && label[grid.Index(a)] == label[grid.Index(b)];
  }
};

CellComponents LabelCellComponents(const Grid& grid);

}  // namespace srmt::env

// BFS labelling of a grid's connected components.
#include "env_server/env/cell_components.hpp"

namespace srmt::env {

CellComponents LabelCellComponents(const Grid& grid) {
  CellComponents out;
  const int rows = grid.rows(), cols = grid.cols();
  const auto& obst = grid.obstacles();
  out.label.assign(size_t(grid.size()), -1);
  std::vector<int32_t> queue(size_t(grid.size()));
  for (int start = 0; start < grid.size(); ++start) {
    if (obst[start] != 0 || out.label[start] >= 0) continue;
    const int32_t id = int32_t(out.cells.size());
    size_t head = 0, tail = 0;
    out.label[start] = id;
    queue[tail++] = start;
    while (head < tail) {
      const int v = queue[head++];
      const int r = v / cols, c = v % cols;
      auto visit = [&](int u) {
        if (obst[u] == 0 && out.label[u] < 0) {
          out.label[u] = id;
          queue[tail++] = u;
        }
      };
      if (r > 0) visit(v - cols);
      if (r + 1 < rows) visit(v + cols);
      if (c > 0) visit(v - 1);
      if (c + 1 < cols) visit(v + 1);
    }
    out.cells.emplace_back();
  }
  for (int v = 0; v < grid.size(); ++v) {
    if (out.label[v] >= 0) out.cells[size_t(out.label[v])].push_back(v);
  }
  return out;
}

}  // namespace srmt::env

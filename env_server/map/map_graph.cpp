// GraphBLAS adjacency, components and BFS over a grid map.
#include "env_server/map/map_graph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "common/util/check.hpp"
#include "env_server/map/distance.hpp"

namespace srmt::env {

MapGraph::MapGraph(const Grid& grid)
    : grid_(grid), rows_(grid.rows()), cols_(grid.cols()), vertex_of_(size_t(grid.size()), -1) {
  const auto& obst = grid.obstacles();
  for (int i = 0; i < grid.size(); ++i) {
    if (obst[i] == 0) {
      vertex_of_[i] = int32_t(cell_of_.size());
      cell_of_.push_back(i);
    }
  }
  // CSR straight from the grid: a cell's neighbours up, left, right, down have increasing
  // vertex ids, so each row comes out sorted (importing was several times faster than building
  // from tuples, which sorts them).
  const GrB_Index n = num_vertices();
  std::vector<GrB_Index> row_ptr(n + 1, 0), col;
  col.reserve(n * 4);
  for (GrB_Index v = 0; v < n; ++v) {
    const int i = cell_of_[v];
    const int r = i / cols_, c = i % cols_;
    auto link = [&](bool inside, int j) {
      if (inside && vertex_of_[j] >= 0) col.push_back(GrB_Index(vertex_of_[j]));
    };
    link(r > 0, i - cols_);
    link(c > 0, i - 1);
    link(c + 1 < cols_, i + 1);
    link(r + 1 < rows_, i + cols_);
    row_ptr[v + 1] = col.size();
  }
  // GrB_Matrix_import_BOOL wants a bool array, which std::vector<bool> is not.
  std::unique_ptr<bool[]> ones(new bool[std::max<size_t>(col.size(), 1)]);
  std::fill(ones.get(), ones.get() + col.size(), true);
  if (col.empty()) {  // import rejects the null arrays an edgeless map would pass
    adjacency_ = NewGrBMatrix(GrB_BOOL, n, n);
  } else {
    EnsureGraphBlas();
    GrB_Matrix a = nullptr;
    SRMT_GRB(GrB_Matrix_import_BOOL(&a, GrB_BOOL, n, n, row_ptr.data(), col.data(), ones.get(),
                                    n + 1, GrB_Index(col.size()), GrB_Index(col.size()),
                                    GrB_CSR_FORMAT));
    adjacency_.reset(a);
  }
  SRMT_GRB(GrB_Matrix_wait(adjacency_.get(), GrB_MATERIALIZE));
}

GrB_Index MapGraph::num_edges() const {
  GrB_Index nvals = 0;
  SRMT_GRB(GrB_Matrix_nvals(&nvals, adjacency_.get()));
  return nvals / 2;
}

int64_t MapGraph::Vertex(Pos p) const {
  if (p.r < 0 || p.r >= rows_ || p.c < 0 || p.c >= cols_) return -1;
  return vertex_of_[size_t(p.r) * cols_ + p.c];
}

Components MapGraph::ConnectedComponents() const {
  const GrB_Index n = num_vertices();
  std::vector<int64_t> raw(size_t(rows_) * cols_, 0);
  if (n > 0) {
    std::vector<GrB_Index> index(n);
    std::vector<int64_t> parent(n), previous(n);
    for (GrB_Index v = 0; v < n; ++v) {
      index[v] = v;
      parent[v] = int64_t(v);
    }
    GrBVectorPtr f = NewGrBVector(GrB_INT64, n);
    SRMT_GRB(GrB_Vector_build_INT64(f.get(), index.data(), parent.data(), n, GrB_MIN_INT64));
    while (true) {
      previous = parent;
      // Hook onto the smallest neighbouring label.
      SRMT_GRB(GrB_mxv(f.get(), nullptr, GrB_MIN_INT64, GrB_MIN_SECOND_SEMIRING_INT64,
                       adjacency_.get(), f.get(), nullptr));
      // Pointer jumping: f[v] = min(f[v], f[f[v]]), so labels travel far in one round.
      GrB_Index count = n;
      SRMT_GRB(GrB_Vector_extractTuples_INT64(index.data(), parent.data(), &count, f.get()));
      SRMT_CHECK_EQ(count, n);
      std::vector<GrB_Index> jump(parent.begin(), parent.end());
      SRMT_GRB(
          GrB_Vector_extract(f.get(), nullptr, GrB_MIN_INT64, f.get(), jump.data(), n, nullptr));
      count = n;
      SRMT_GRB(GrB_Vector_extractTuples_INT64(index.data(), parent.data(), &count, f.get()));
      if (parent == previous) break;
    }
    for (GrB_Index v = 0; v < n; ++v) raw[size_t(cell_of_[index[v]])] = parent[v];
  }
  return Components::FromLabels(grid_, raw);
}

std::vector<int32_t> MapGraph::Distances(Pos goal) const {
  const int64_t g = Vertex(goal);
  if (g < 0) {
    throw std::invalid_argument(
        fmt::format("goal ({}, {}) is not a free cell of the map", goal.r, goal.c));
  }
  const GrB_Index n = num_vertices();
  GrBVectorPtr level = NewGrBVector(GrB_INT32, n);
  GrBVectorPtr frontier = NewGrBVector(GrB_BOOL, n);
  SRMT_GRB(GrB_Vector_setElement_BOOL(frontier.get(), true, GrB_Index(g)));
  GrB_Index frontier_size = 1;
  for (int32_t depth = 0; frontier_size > 0; ++depth) {
    // level<frontier> = depth
    SRMT_GRB(GrB_Vector_assign_INT32(level.get(), frontier.get(), nullptr, depth, GrB_ALL, n,
                                     GrB_DESC_S));
    // frontier<!level, replace> = frontier lor.land A
    SRMT_GRB(GrB_vxm(frontier.get(), level.get(), nullptr, GrB_LOR_LAND_SEMIRING_BOOL,
                     frontier.get(), adjacency_.get(), GrB_DESC_RSC));
    SRMT_GRB(GrB_Vector_nvals(&frontier_size, frontier.get()));
  }
  GrB_Index count = 0;
  SRMT_GRB(GrB_Vector_nvals(&count, level.get()));
  std::vector<GrB_Index> index(count);
  std::vector<int32_t> value(count);
  SRMT_GRB(GrB_Vector_extractTuples_INT32(index.data(), value.data(), &count, level.get()));
  std::vector<int32_t> dist(size_t(rows_) * cols_, kUnreachable);
  for (GrB_Index k = 0; k < count; ++k) dist[size_t(cell_of_[index[k]])] = value[k];
  return dist;
}

}  // namespace srmt::env

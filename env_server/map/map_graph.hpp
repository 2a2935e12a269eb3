// The map as a graph G = (V, E) on SuiteSparse:GraphBLAS: free cells, 4-neighbour edges.
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/components.hpp"
#include "env_server/map/graphblas.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

// Vertices are the free cells in row-major order; the adjacency matrix is boolean, n x n and
// symmetric. This is the oracle and the component tool; the hot paths use the plain kernels,
// DistanceField (distance.hpp) and Components (components.hpp), because GraphBLAS pays a few
// calls per BFS level: on a 65x65 learn-to-follow maze (bench/bench_map_bfs.cpp, 2 shared
// cores) a distance field took ~2-4 ms here vs ~40-60 us plain (~60x), components ~1.4 ms vs
// ~25-35 us (~40-60x). Tests check both against each other on every map source. Immutable after
// construction; concurrent const calls are safe (each call makes its own output objects; the
// adjacency matrix is materialised, so GraphBLAS only reads it).
class MapGraph {
 public:
  explicit MapGraph(const Grid& grid);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  const Grid& grid() const { return grid_; }
  GrB_Index num_vertices() const { return GrB_Index(cell_of_.size()); }
  GrB_Index num_edges() const;  // undirected edges
  // Vertex id of a cell, or -1 for obstacles and cells outside the map.
  int64_t Vertex(Pos p) const;
  Pos Cell(GrB_Index v) const { return {cell_of_[v] / cols_, cell_of_[v] % cols_}; }
  GrB_Matrix adjacency() const { return adjacency_.get(); }

  // Min-label propagation with pointer jumping (f = min(f, A min.second f); f = min(f, f[f]))
  // until stable, then canonicalised; equal to Components(grid). (FastSV's extra hooking steps
  // were tried: on these grids they needed as many rounds, so each round only cost more.)
  Components ConnectedComponents() const;
  // Level-synchronous BFS from `goal`: frontier<!visited> = frontier lor.land A. Result per grid
  // cell (row-major) with kUnreachable off the goal's component, like DistanceField::values().
  // Throws std::invalid_argument if goal is not a free cell.
  std::vector<int32_t> Distances(Pos goal) const;

 private:
  Grid grid_;
  int rows_ = 0;
  int cols_ = 0;
  std::vector<int32_t> vertex_of_;  // per grid cell, -1 on obstacles
  std::vector<int32_t> cell_of_;    // per vertex
  GrBMatrixPtr adjacency_;
};

}  // namespace srmt::env

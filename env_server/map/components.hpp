// Connected components of a map's free cells (4-neighbourhood), with the cells of each.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

inline constexpr int32_t kNoComponent = -1;

// Components are numbered 0.. in the row-major order of their first cell, so any two correct
// labellings of the same grid are equal (the GraphBLAS one in map_graph.hpp is checked against
// this one in tests). Used for lifelong goal sampling (a new goal is drawn uniformly from the
// agent's component) and to check that goals are reachable.
class Components {
 public:
  Components() = default;
  // Plain queue flood fill: the kernel environments use (~40-60x faster than
  // MapGraph::ConnectedComponents, see bench/bench_map_bfs.cpp).
  explicit Components(const Grid& grid);
  // Canonicalises any labelling with one label per component (kNoComponent on obstacles).
  static Components FromLabels(const Grid& grid, const std::vector<int64_t>& labels);

  int count() const { return int(offsets_.size()) - 1; }
  int32_t Label(Pos p) const { return labels_[size_t(p.r) * cols_ + p.c]; }
  // Per grid cell, row-major; kNoComponent on obstacles.
  const std::vector<int32_t>& labels() const { return labels_; }
  int Size(int label) const { return offsets_[label + 1] - offsets_[label]; }
  // Cell indices (r * cols + c) of component `label`, ascending.
  std::span<const int32_t> Cells(int label) const {
    return {cells_.data() + offsets_[label], size_t(Size(label))};
  }
  int Largest() const;  // label of the largest component (lowest label on ties), -1 if none
  // Both free and in the same component.
  bool Connected(Pos a, Pos b) const;

  friend bool operator==(const Components& a, const Components& b) {
    return a.labels_ == b.labels_;
  }

 private:
  void BuildCellLists();

  int rows_ = 0;
  int cols_ = 0;
  std::vector<int32_t> labels_;
  std::vector<int32_t> offsets_{0};  // cells_[offsets_[k], offsets_[k+1]) belong to component k
  std::vector<int32_t> cells_;
};

}  // namespace srmt::env

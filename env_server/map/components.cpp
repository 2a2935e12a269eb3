// Flood-fill connected components and their cell lists.
#include "env_server/map/components.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace srmt::env {

Components::Components(const Grid& grid)
    : rows_(grid.rows()), cols_(grid.cols()), labels_(size_t(grid.size()), kNoComponent) {
  const auto& obst = grid.obstacles();
  std::vector<int32_t> queue(size_t(grid.size()));
  int32_t next = 0;
  for (int s = 0; s < grid.size(); ++s) {
    if (obst[s] != 0 || labels_[s] != kNoComponent) continue;
    size_t head = 0, tail = 0;
    labels_[s] = next;
    queue[tail++] = s;
    while (head < tail) {
      const int v = queue[head++];
      const int r = v / cols_, c = v % cols_;
      auto visit = [&](int u) {
        if (obst[u] == 0 && labels_[u] == kNoComponent) {
          labels_[u] = next;
          queue[tail++] = u;
        }
      };
      if (r > 0) visit(v - cols_);
      if (r + 1 < rows_) visit(v + cols_);
      if (c > 0) visit(v - 1);
      if (c + 1 < cols_) visit(v + 1);
    }
    ++next;
  }
  BuildCellLists();
}

Components Components::FromLabels(const Grid& grid, const std::vector<int64_t>& labels) {
  if (labels.size() != size_t(grid.size())) {
    throw std::invalid_argument(
        fmt::format("{} component labels for a {}-cell grid", labels.size(), grid.size()));
  }
  Components out;
  out.rows_ = grid.rows();
  out.cols_ = grid.cols();
  out.labels_.assign(labels.size(), kNoComponent);
  // Renumber by first appearance in row-major order; labels are arbitrary int64 ids.
  std::unordered_map<int64_t, int32_t> canonical;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (grid.obstacles()[i] != 0) continue;
    auto [it, inserted] = canonical.emplace(labels[i], int32_t(canonical.size()));
    out.labels_[i] = it->second;
  }
  out.BuildCellLists();
  return out;
}

void Components::BuildCellLists() {
  int32_t n = 0;
  for (int32_t l : labels_) n = std::max(n, l + 1);
  offsets_.assign(size_t(n) + 1, 0);
  for (int32_t l : labels_) {
    if (l != kNoComponent) ++offsets_[l + 1];
  }
  for (int32_t k = 0; k < n; ++k) offsets_[k + 1] += offsets_[k];
  cells_.assign(size_t(offsets_[n]), 0);
  std::vector<int32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (size_t i = 0; i < labels_.size(); ++i) {
    if (labels_[i] != kNoComponent) cells_[fill[labels_[i]]++] = int32_t(i);
  }
}

int Components::Largest() const {
  int best = -1;
  for (int k = 0; k < count(); ++k) {
    if (best < 0 || Size(k) > Size(best)) best = k;
  }
  return best;
}

bool Components::Connected(Pos a, Pos b) const {
  auto in = [this](Pos p) { return p.r >= 0 && p.r < rows_ && p.c >= 0 && p.c < cols_; };
  if (!in(a) || !in(b)) return false;
  const int32_t la = Label(a);
  return la != kNoComponent && la == Label(b);
}

}  // namespace srmt::env

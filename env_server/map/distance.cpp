// Plain BFS distance fields and their cache.
#include "env_server/map/distance.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace srmt::env {

DistanceField::DistanceField(const Grid& grid, Pos goal)
    : cols_(grid.cols()), goal_(goal), dist_(size_t(grid.size()), kUnreachable) {
  if (!grid.IsFree(goal)) {
    throw std::invalid_argument(
        fmt::format("goal ({}, {}) is not a free cell of the map", goal.r, goal.c));
  }
  const int rows = grid.rows();
  const int cols = grid.cols();
  const auto& obst = grid.obstacles();
  std::vector<int32_t> queue(size_t(grid.size()));
  size_t head = 0, tail = 0;
  const int g = grid.Index(goal);
  dist_[g] = 0;
  queue[tail++] = g;
  while (head < tail) {
    const int v = queue[head++];
    const int r = v / cols, c = v % cols;
    const int32_t d = dist_[v] + 1;
    auto visit = [&](int u) {
      if (obst[u] == 0 && dist_[u] == kUnreachable) {
        dist_[u] = d;
        queue[tail++] = u;
      }
    };
    if (r > 0) visit(v - cols);
    if (r + 1 < rows) visit(v + cols);
    if (c > 0) visit(v - 1);
    if (c + 1 < cols) visit(v + 1);
  }
}

std::shared_ptr<const DistanceField> DistanceCache::Get(const Grid& grid, Pos goal,
                                                        uint64_t grid_hash) {
  const Key key{grid_hash, grid.Index(goal)};
  {
    std::lock_guard lock(mu_);
    auto it = fields_.find(key);
    if (it != fields_.end()) {
      ++hits_;
      return it->second;
    }
  }
  // Built outside the lock so other threads are not blocked; a concurrent duplicate build of
  // the same key is harmless (identical content, first insert wins).
  auto field = std::make_shared<const DistanceField>(grid, goal);
  std::lock_guard lock(mu_);
  ++misses_;
  auto [it, inserted] = fields_.emplace(key, field);
  if (inserted) {
    order_.push_back(key);
    if (fields_.size() > max_fields_) {
      const size_t evict = order_.size() / 2;
      for (size_t i = 0; i < evict; ++i) fields_.erase(order_[i]);
      order_.erase(order_.begin(), order_.begin() + long(evict));
    }
  }
  return it->second;
}

size_t DistanceCache::size() const {
  std::lock_guard lock(mu_);
  return fields_.size();
}
uint64_t DistanceCache::hits() const {
  std::lock_guard lock(mu_);
  return hits_;
}
uint64_t DistanceCache::misses() const {
  std::lock_guard lock(mu_);
  return misses_;
}

DistanceCache& DistanceCache::Global() {
  static DistanceCache cache;
  return cache;
}

}  // namespace srmt::env

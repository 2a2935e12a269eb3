// Follower's static penalties: one BFS per free cell.
#include "env_server/map/penalty_map.hpp"

#include <algorithm>

namespace srmt::env {

PenaltyMap::PenaltyMap(const Grid& grid)
    : cols_(grid.cols()), mean_(size_t(grid.size()), 0.0), penalty_(size_t(grid.size()), 0.0f) {
  const int rows = grid.rows(), cols = grid.cols(), n = grid.size();
  const auto& obst = grid.obstacles();
  std::vector<int32_t> dist(size_t(n), -1);
  std::vector<int32_t> queue(static_cast<size_t>(n));
  double max_mean = 0.0;
  for (int s = 0; s < n; ++s) {
    if (obst[size_t(s)] != 0) continue;
    std::fill(dist.begin(), dist.end(), -1);
    size_t head = 0, tail = 0;
    dist[size_t(s)] = 0;
    queue[tail++] = s;
    int64_t sum = 0;
    while (head < tail) {
      const int v = queue[head++];
      const int r = v / cols, c = v % cols;
      const int32_t d = dist[size_t(v)] + 1;
      auto visit = [&](int u) {
        if (obst[size_t(u)] == 0 && dist[size_t(u)] < 0) {
          dist[size_t(u)] = d;
          sum += d;
          queue[tail++] = u;
        }
      };
      if (r > 0) visit(v - cols);
      if (r + 1 < rows) visit(v + cols);
      if (c > 0) visit(v - 1);
      if (c + 1 < cols) visit(v + 1);
    }
    const size_t reached = tail - 1;  // the start itself (distance 0) is not counted
    mean_[size_t(s)] = reached > 0 ? double(sum) / double(reached) : 0.0;
    max_mean = std::max(max_mean, mean_[size_t(s)]);
  }
  for (int s = 0; s < n; ++s) {
    if (obst[size_t(s)] != 0) continue;
    penalty_[size_t(s)] = mean_[size_t(s)] > 0.0 ? float(max_mean / mean_[size_t(s)]) : 1.0f;
  }
}

std::shared_ptr<const PenaltyMap> PenaltyMapCache::Get(const Grid& grid) {
  const uint64_t key = grid.Hash();
  {
    std::lock_guard lock(mu_);
    if (auto it = maps_.find(key); it != maps_.end()) return it->second;
  }
  auto map = std::make_shared<const PenaltyMap>(grid);  // built outside the lock
  std::lock_guard lock(mu_);
  return maps_.emplace(key, std::move(map)).first->second;
}

PenaltyMapCache& PenaltyMapCache::Global() {
  static PenaltyMapCache cache;
  return cache;
}

}  // namespace srmt::env

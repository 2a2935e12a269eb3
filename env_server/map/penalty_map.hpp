// Follower's static cost map (learn-to-follow, follower_cpp/planner.h): central cells, which many
// shortest paths cross, cost more to enter than peripheral ones.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// penalty[cell] = max over free cells of mean_dist / mean_dist[cell], where mean_dist[cell] is
// the mean BFS distance from the cell to every other cell reachable from it. At least 1 on free
// cells (1 at the most peripheral cell); 0 on obstacles. A free cell that reaches no other cell
// (Follower divides 0 by 0 there) gets 1.
class PenaltyMap {
 public:
  explicit PenaltyMap(const Grid& grid);
  float At(int index) const { return penalty_[size_t(index)]; }
  float At(Pos p) const { return penalty_[size_t(p.r) * size_t(cols_) + size_t(p.c)]; }
  const std::vector<float>& values() const { return penalty_; }
  // The per-cell mean BFS distances the penalties are made of (0 on obstacles).
  const std::vector<double>& mean_distances() const { return mean_; }

 private:
  int cols_;
  std::vector<double> mean_;
  std::vector<float> penalty_;
};

// Penalty maps cached per grid (one BFS per free cell makes them O(cells^2) to build: about
// 10 ms for a 65x65 maze, seconds for a 256x256 city map). Thread-safe.
class PenaltyMapCache {
 public:
  std::shared_ptr<const PenaltyMap> Get(const Grid& grid);
  static PenaltyMapCache& Global();

 private:
  std::mutex mu_;
  std::unordered_map<uint64_t, std::shared_ptr<const PenaltyMap>> maps_;
};

}  // namespace srmt::env

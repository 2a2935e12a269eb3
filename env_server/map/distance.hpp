// Distance-to-goal fields (plain queue BFS over 4-connected free cells) and a thread-safe cache
// of them shared by all environments of a process, keyed by (map, goal).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

inline constexpr int32_t kUnreachable = -1;

// dist[cell] = number of moves from cell to goal, or kUnreachable (obstacles included).
class DistanceField {
 public:
  DistanceField(const Grid& grid, Pos goal);
  int32_t At(Pos p) const { return dist_[size_t(p.r) * cols_ + p.c]; }
  int32_t AtIndex(int index) const { return dist_[index]; }
  const std::vector<int32_t>& values() const { return dist_; }
  Pos goal() const { return goal_; }

 private:
  int cols_;
  Pos goal_;
  std::vector<int32_t> dist_;
};

// Distance fields cached per (grid hash, goal). Thread-safe; fields are immutable once built and
// handed out as shared_ptr, so readers never lock after Get returns. Bounded: when more than
// `max_fields` are held the oldest-inserted half is evicted (live shared_ptrs stay valid).
class DistanceCache {
 public:
  explicit DistanceCache(size_t max_fields = 1 << 16) : max_fields_(max_fields) {}
  std::shared_ptr<const DistanceField> Get(const Grid& grid, Pos goal) {
    return Get(grid, goal, grid.Hash());
  }
  // With the grid's Hash() computed once by the caller (hashing a large map on every lookup
  // costs more than the lookup).
  std::shared_ptr<const DistanceField> Get(const Grid& grid, Pos goal, uint64_t grid_hash);
  size_t size() const;
  uint64_t hits() const;
  uint64_t misses() const;

  // The process-wide cache used by environments unless they are given another one.
  static DistanceCache& Global();

 private:
  struct Key {
    uint64_t grid_hash;
    int32_t goal_index;
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return size_t(k.grid_hash ^ (uint64_t(uint32_t(k.goal_index)) * 0x9E3779B97F4A7C15ull));
    }
  };
  mutable std::mutex mu_;
  size_t max_fields_;
  std::unordered_map<Key, std::shared_ptr<const DistanceField>, KeyHash> fields_;
  std::vector<Key> order_;
  uint64_t hits_ = 0;
  uint64_t misses_ = 0;
};

}  // namespace srmt::env

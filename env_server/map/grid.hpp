// A grid map: free cells and obstacles, positions as (row, col), without POGEMA's padding.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace srmt::env {

struct Pos {
  int r = 0;
  int c = 0;
  friend bool operator==(const Pos&, const Pos&) = default;
  friend auto operator<=>(const Pos&, const Pos&) = default;
};

// Obstacle grid, row-major. Cell index = r * cols + c.
class Grid {
 public:
  Grid() = default;
  Grid(int rows, int cols);  // all free
  Grid(int rows, int cols, std::vector<uint8_t> obstacles);

  // POGEMA string map, read as GridConfig.str_map_to_list reads it: rows separated by '\n'
  // (blank lines and surrounding spaces ignored); '#' obstacle; every other symbol a free cell:
  // '.' a possible start and target, '@' a possible start only, '$' a possible target only,
  // '!' neither, 'a'..'z' the start and 'A'..'Z' the goal of the agent of that letter (both
  // also possible starts and targets). Throws std::invalid_argument naming the offending
  // row/column on any other character or ragged rows, and, as POGEMA, when start and goal
  // letters do not pair up or letters are mixed with '@', '$' or '!'.
  static Grid FromString(std::string_view text);
  std::string ToString() const;  // '.' and '#', rows joined by '\n'

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  bool InBounds(Pos p) const { return p.r >= 0 && p.r < rows_ && p.c >= 0 && p.c < cols_; }
  bool IsObstacle(Pos p) const { return obstacles_[Index(p)] != 0; }
  // Free and inside the map.
  bool IsFree(Pos p) const { return InBounds(p) && obstacles_[Index(p)] == 0; }
  int Index(Pos p) const { return p.r * cols_ + p.c; }
  Pos At(int index) const { return {index / cols_, index % cols_}; }
  const std::vector<uint8_t>& obstacles() const { return obstacles_; }
  void SetObstacle(Pos p, bool obstacle) { obstacles_[Index(p)] = obstacle ? 1 : 0; }

  // POGEMA's possible_agents_xy / possible_targets_xy, row-major: the cells a generated start
  // or goal may take. Empty unless the map string had a '@', '$' or '!' (POGEMA's None: then
  // starts and goals come from the connected components).
  const std::vector<Pos>& possible_agents_xy() const { return possible_agents_xy_; }
  const std::vector<Pos>& possible_targets_xy() const { return possible_targets_xy_; }
  // Starts and goals fixed by letters in the map ('a' with 'A', ...), in letter order; empty
  // when the map had none.
  const std::vector<Pos>& marked_agents_xy() const { return marked_agents_xy_; }
  const std::vector<Pos>& marked_targets_xy() const { return marked_targets_xy_; }

  // 64-bit content hash (dimensions and obstacles), used as a cache key.
  uint64_t Hash() const;

  friend bool operator==(const Grid& a, const Grid& b) {
    return a.rows_ == b.rows_ && a.cols_ == b.cols_ && a.obstacles_ == b.obstacles_;
  }

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint8_t> obstacles_;
  std::vector<Pos> possible_agents_xy_;
  std::vector<Pos> possible_targets_xy_;
  std::vector<Pos> marked_agents_xy_;
  std::vector<Pos> marked_targets_xy_;
};

// The five actions in POGEMA's order: 0 stay, 1 up, 2 down, 3 left, 4 right.
inline constexpr int kNumActions = 5;
inline constexpr int kActionDr[kNumActions] = {0, -1, 1, 0, 0};
inline constexpr int kActionDc[kNumActions] = {0, 0, 0, -1, 1};
inline Pos Move(Pos p, int action) { return {p.r + kActionDr[action], p.c + kActionDc[action]}; }
// The action that moves from `from` to `to`: 0 when `to` is `from` or not a neighbour.
inline int ActionBetween(Pos from, Pos to) {
  for (int a = 1; a < kNumActions; ++a) {
    if (Move(from, a) == to) return a;
  }
  return 0;
}

}  // namespace srmt::env

// The SRMT paper's Bottleneck task: two rooms joined by a one-cell corridor.
#pragma once

#include <array>
#include <cstdint>

#include "env_server/map/grid.hpp"

namespace srmt::env {

inline constexpr int kBottleneckCols = 9;
inline constexpr int kBottleneckRoomRows = 2;
inline constexpr int kBottleneckCorridorCol = 4;

// Rows [0, 2) and [2 + L, 4 + L) are free rooms of 9 columns; rows [2, 2 + L) are obstacles
// except column 4 (Aloriosa/srmt env/test-bottlenecks-9-31000.yaml). Throws
// std::invalid_argument unless corridor_length >= 1.
Grid BottleneckGrid(int corridor_length);

struct BottleneckTask {
  int corridor_length = 0;
  Grid grid;
  // Agent 0 starts in the upper room and has its goal in the lower one; agent 1 the reverse.
  std::array<Pos, 2> agents_xy;
  std::array<Pos, 2> targets_xy;
  int max_episode_steps = 0;  // 2 L + 100, as the paper's test setting
};

// Cells drawn uniformly in each room, in the reference's draw order (agent 0 start, agent 1
// start, agent 0 goal, agent 1 goal; row then column), from our own PRNG. Use with
// collision_system block_both, on_target finish, obs_radius 2.
BottleneckTask GenerateBottleneck(int corridor_length, uint64_t seed);

}  // namespace srmt::env

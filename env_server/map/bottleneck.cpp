// Bottleneck maps and tasks.
#include "env_server/map/bottleneck.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <vector>

#include "common/util/rng.hpp"

namespace srmt::env {

Grid BottleneckGrid(int corridor_length) {
  if (corridor_length < 1) {
    throw std::invalid_argument(
        fmt::format("bottleneck corridor_length must be >= 1, got {}", corridor_length));
  }
  const int rows = 2 * kBottleneckRoomRows + corridor_length;
  Grid grid(rows, kBottleneckCols);
  for (int r = kBottleneckRoomRows; r < kBottleneckRoomRows + corridor_length; ++r) {
    for (int c = 0; c < kBottleneckCols; ++c) {
      if (c != kBottleneckCorridorCol) grid.SetObstacle({r, c}, true);
    }
  }
  return grid;
}

BottleneckTask GenerateBottleneck(int corridor_length, uint64_t seed) {
  BottleneckTask task;
  task.corridor_length = corridor_length;
  task.grid = BottleneckGrid(corridor_length);
  task.max_episode_steps = 2 * corridor_length + 100;
  util::Rng rng(seed);
  const int lower = kBottleneckRoomRows + corridor_length;
  auto cell_in = [&](int first_row) {
    const int r = first_row + int(rng.Below(kBottleneckRoomRows));
    const int c = int(rng.Below(kBottleneckCols));
    return Pos{r, c};
  };
  task.agents_xy[0] = cell_in(0);
  task.agents_xy[1] = cell_in(lower);
  task.targets_xy[0] = cell_in(lower);
  task.targets_xy[1] = cell_in(0);
  return task;
}

}  // namespace srmt::env

// Maze generation.
#include "env_server/map/maze.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <vector>

#include "common/util/rng.hpp"

namespace srmt::env {

Grid GenerateMaze(const MazeSettings& s, uint64_t seed) {
  if (s.width <= 0 || s.height <= 0 || s.wall_components < 0) {
    throw std::invalid_argument(
        fmt::format("maze needs positive width and height and wall_components >= 0, got {}x{}, {}",
                    s.width, s.height, s.wall_components));
  }
  util::Rng rng(seed);
  const int rows = (s.height / 2) * 2 + 3;
  const int cols = (s.width / 2) * 2 + 3;
  std::vector<uint8_t> g(size_t(rows) * cols, 0);
  auto at = [&](int r, int c) -> uint8_t& { return g[size_t(r) * cols + c]; };
  for (int c = 0; c < cols; ++c) at(0, c) = at(rows - 1, c) = 1;
  for (int r = 0; r < rows; ++r) at(r, 0) = at(r, cols - 1) = 1;

  const int walls = s.wall_components == 0
                        ? 0
                        : int(double(rows) * cols * s.obstacle_density / s.wall_components);
  for (int w = 0; w < walls; ++w) {
    int c = int(rng.Below(uint64_t(cols / 2))) * 2;
    int r = int(rng.Below(uint64_t(rows / 2))) * 2;
    at(r, c) = 1;
    int dr = 0, dc = 0;  // last step; (0, 0) before the first
    for (int k = 0; k < s.wall_components; ++k) {
      // Candidate steps in the toolbox's order: left, right, up, down.
      struct Step {
        int dr, dc;
      };
      Step steps[4];
      double weight[4];
      int n = 0;
      auto add = [&](bool ok, int sr, int sc) {
        if (!ok) return;
        steps[n] = {sr, sc};
        weight[n] = (sr == dr && sc == dc) ? s.go_straight : 1.0 - s.go_straight;
        ++n;
      };
      add(c > 1, 0, -2);
      add(c < cols - 2, 0, 2);
      add(r > 1, -2, 0);
      add(r < rows - 2, 2, 0);
      if (n == 0) break;
      bool all_straight = true;
      double total = 0;
      for (int i = 0; i < n; ++i) {
        all_straight = all_straight && weight[i] == s.go_straight;
        total += weight[i];
      }
      int pick = n - 1;
      if (all_straight) {
        pick = int(rng.Below(uint64_t(n)));
      } else {
        double u = rng.Uniform() * total;
        for (int i = 0; i < n; ++i) {
          if (u < weight[i]) {
            pick = i;
            break;
          }
          u -= weight[i];
        }
      }
      dr = steps[pick].dr;
      dc = steps[pick].dc;
      const int nr = r + dr, nc = c + dc;
      if (at(nr, nc) == 0) {
        at(nr, nc) = 1;
        at(r + dr / 2, c + dc / 2) = 1;
        r = nr;
        c = nc;
      }
    }
  }
  std::vector<uint8_t> inner;
  inner.reserve(size_t(rows - 2) * (cols - 2));
  for (int r = 1; r + 1 < rows; ++r) {
    for (int c = 1; c + 1 < cols; ++c) inner.push_back(at(r, c));
  }
  return Grid(rows - 2, cols - 2, std::move(inner));
}

MazeSettings MazeRangeSettings::Sample(uint64_t seed) const {
  util::Rng rng(seed);
  MazeSettings s;
  s.width = int(rng.Between(width_min, width_max));
  s.height = int(rng.Between(height_min, height_max));
  s.obstacle_density = rng.Uniform(obstacle_density_min, obstacle_density_max);
  s.wall_components = int(rng.Between(wall_components_min, wall_components_max));
  s.go_straight = rng.Uniform(go_straight_min, go_straight_max);
  return s;
}

}  // namespace srmt::env

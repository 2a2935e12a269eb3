// Seeded maze maps, like pogema-toolbox's MazeGenerator (after PRIMAL2's map generator).
#pragma once

#include <cstdint>

#include "env_server/map/grid.hpp"

namespace srmt::env {

struct MazeSettings {
  int width = 17;
  int height = 17;
  double obstacle_density = 0.3;
  int wall_components = 4;   // segments per wall
  double go_straight = 0.8;  // weight of continuing a wall in its direction
};

// Walls grow from random even cells of a ((h/2)*2+3) x ((w/2)*2+3) bordered grid in two-cell
// steps, preferring to go straight; the border is cut off, so the result is
// ((h/2)*2+1) x ((w/2)*2+1) (65 x 65 for learn-to-follow's 64 settings). Throws
// std::invalid_argument on non-positive sizes or negative wall_components.
Grid GenerateMaze(const MazeSettings& settings, uint64_t seed);

struct MazeRangeSettings {
  int width_min = 5;
  int width_max = 9;
  int height_min = 5;
  int height_max = 9;
  double obstacle_density_min = 0.0;
  double obstacle_density_max = 1.0;
  int wall_components_min = 1;
  int wall_components_max = 8;
  double go_straight_min = 0.75;
  double go_straight_max = 0.85;
  MazeSettings Sample(uint64_t seed) const;
};

}  // namespace srmt::env

// Seeded random obstacle maps: POGEMA's GridConfig(size, density) and pogema-toolbox's sets.
#pragma once

#include <cstdint>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// POGEMA's random grid: every cell independently an obstacle with probability `density`
// (numpy's binomial(1, density) per cell there; our own PRNG here, so not the same cells).
// Throws std::invalid_argument on non-positive sizes or density outside [0, 1].
Grid GenerateRandomGrid(int rows, int cols, double density, uint64_t seed);

// One map of pogema-toolbox's random sets (01-random): exactly
// floor(width * height * obstacle_density) obstacles at uniformly drawn distinct cells.
struct RandomMapSettings {
  int width = 17;
  int height = 17;
  double obstacle_density = 0.2;
};
Grid GenerateRandomMap(const RandomMapSettings& settings, uint64_t seed);

// The ranges the toolbox samples its random map settings from.
struct RandomMapRangeSettings {
  int width_min = 17;
  int width_max = 21;
  int height_min = 17;
  int height_max = 21;
  double obstacle_density_min = 0.1;
  double obstacle_density_max = 0.3;
  RandomMapSettings Sample(uint64_t seed) const;
};

}  // namespace srmt::env

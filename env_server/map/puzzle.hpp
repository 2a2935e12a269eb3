// Small cooperative puzzle maps, in the style of pogema-benchmark's 05-puzzles.
#pragma once

#include <cstdint>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// The benchmark's 16 puzzles are 5x5 with 9..20 free cells, all connected, each with at least
// one cut cell (a free cell whose removal disconnects the rest), so agents must take turns.
struct PuzzleSettings {
  int size = 5;
  double density_min = 0.2;
  double density_max = 0.64;
  int min_free = 9;
  int max_free = 20;
};

// True if `grid` meets those criteria (free-cell count in [min_free, max_free], one component,
// a cut cell).
bool IsCooperativePuzzle(const Grid& grid, const PuzzleSettings& settings = {});

// Draws a density, then Bernoulli obstacles, until IsCooperativePuzzle holds (same seed, same
// map). Throws std::invalid_argument on bad settings and std::runtime_error if 100000 draws
// find none.
Grid GeneratePuzzle(const PuzzleSettings& settings, uint64_t seed);

}  // namespace srmt::env

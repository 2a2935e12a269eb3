// Puzzle generation by rejection sampling.
#include "env_server/map/puzzle.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <vector>

#include "common/util/rng.hpp"
#include "env_server/map/components.hpp"

namespace srmt::env {

bool IsCooperativePuzzle(const Grid& grid, const PuzzleSettings& settings) {
  int free = 0;
  for (uint8_t o : grid.obstacles()) free += o == 0;
  if (free < settings.min_free || free > settings.max_free) return false;
  if (Components(grid).count() != 1) return false;
  // Maps are tiny, so test every cell as a cut cell by removing it.
  Grid probe = grid;
  for (int i = 0; i < grid.size(); ++i) {
    if (grid.obstacles()[i] != 0) continue;
    probe.SetObstacle(grid.At(i), true);
    const bool cut = Components(probe).count() > 1;
    probe.SetObstacle(grid.At(i), false);
    if (cut) return true;
  }
  return false;
}

Grid GeneratePuzzle(const PuzzleSettings& s, uint64_t seed) {
  if (s.size < 2 || !(s.density_min >= 0 && s.density_min <= s.density_max && s.density_max <= 1) ||
      s.min_free > s.max_free) {
    throw std::invalid_argument(fmt::format(
        "puzzle settings: need size >= 2, 0 <= density_min <= density_max <= 1 and min_free <= "
        "max_free, got size {}, density [{}, {}], free [{}, {}]",
        s.size, s.density_min, s.density_max, s.min_free, s.max_free));
  }
  util::Rng rng(seed);
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const double density = rng.Uniform(s.density_min, s.density_max);
    std::vector<uint8_t> obstacles(size_t(s.size) * s.size);
    for (uint8_t& cell : obstacles) cell = rng.Bernoulli(density) ? 1 : 0;
    Grid grid(s.size, s.size, std::move(obstacles));
    if (IsCooperativePuzzle(grid, s)) return grid;
  }
  throw std::runtime_error(
      fmt::format("no cooperative {}x{} puzzle found for seed {}", s.size, s.size, seed));
}

}  // namespace srmt::env

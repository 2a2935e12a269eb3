// Random obstacle maps.
#include "env_server/map/random_map.hpp"

#include <fmt/format.h>

#include <numeric>
#include <stdexcept>
#include <vector>

#include "common/util/rng.hpp"

namespace srmt::env {
namespace {

void CheckShape(int rows, int cols, double density) {
  if (rows <= 0 || cols <= 0) {
    throw std::invalid_argument(
        fmt::format("random map size must be positive, got {}x{}", rows, cols));
  }
  if (!(density >= 0.0 && density <= 1.0)) {
    throw std::invalid_argument(
        fmt::format("random map density must be in [0, 1], got {}", density));
  }
}

}  // namespace

Grid GenerateRandomGrid(int rows, int cols, double density, uint64_t seed) {
  CheckShape(rows, cols, density);
  util::Rng rng(seed);
  std::vector<uint8_t> obstacles(size_t(rows) * cols);
  for (uint8_t& cell : obstacles) cell = rng.Bernoulli(density) ? 1 : 0;
  return Grid(rows, cols, std::move(obstacles));
}

Grid GenerateRandomMap(const RandomMapSettings& s, uint64_t seed) {
  CheckShape(s.height, s.width, s.obstacle_density);
  util::Rng rng(seed);
  const size_t total = size_t(s.width) * s.height;
  const size_t count = size_t(double(total) * s.obstacle_density);
  // A partial Fisher-Yates shuffle draws `count` distinct cells uniformly, like the toolbox's
  // retry-until-free loop but in O(count).
  std::vector<int32_t> cells(total);
  std::iota(cells.begin(), cells.end(), 0);
  std::vector<uint8_t> obstacles(total, 0);
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + size_t(rng.Below(total - i));
    std::swap(cells[i], cells[j]);
    obstacles[size_t(cells[i])] = 1;
  }
  return Grid(s.height, s.width, std::move(obstacles));
}

RandomMapSettings RandomMapRangeSettings::Sample(uint64_t seed) const {
  util::Rng rng(seed);
  RandomMapSettings s;
  s.width = int(rng.Between(width_min, width_max));
  s.height = int(rng.Between(height_min, height_max));
  s.obstacle_density = rng.Uniform(obstacle_density_min, obstacle_density_max);
  return s;
}

}  // namespace srmt::env

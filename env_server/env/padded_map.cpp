// Construction of the padded map and its float copies used for observation row copies.
#include "env_server/env/padded_map.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace srmt::env {

PaddedMap::PaddedMap(const Grid& grid, int obs_radius)
    : r_(obs_radius), rows_(grid.rows() + 2 * obs_radius), cols_(grid.cols() + 2 * obs_radius) {
  if (obs_radius < 1) {
    throw std::invalid_argument(fmt::format("obs_radius must be >= 1, got {}", obs_radius));
  }
  for (int a = 0; a < kNumActions; ++a) delta_[a] = kActionDr[a] * cols_ + kActionDc[a];
  obstacle_.assign(size_t(size()), 0);
  inner_.assign(size_t(size()), -1);
  // The ring at offset r-1 is wall; cells further out stay free (POGEMA's empty_outside), so
  // an agent near the edge sees the ring and open space beyond it.
  const int ring_top = r_ - 1, ring_bottom = rows_ - r_, ring_left = r_ - 1,
            ring_right = cols_ - r_;
  for (int c = ring_left; c <= ring_right; ++c) {
    obstacle_[size_t(ring_top) * cols_ + c] = 1;
    obstacle_[size_t(ring_bottom) * cols_ + c] = 1;
  }
  for (int r = ring_top; r <= ring_bottom; ++r) {
    obstacle_[size_t(r) * cols_ + ring_left] = 1;
    obstacle_[size_t(r) * cols_ + ring_right] = 1;
  }
  for (int r = 0; r < grid.rows(); ++r) {
    for (int c = 0; c < grid.cols(); ++c) {
      const int cell = Pad({r, c});
      obstacle_[size_t(cell)] = grid.IsObstacle({r, c}) ? 1 : 0;
      inner_[size_t(cell)] = grid.Index({r, c});
    }
  }
  obstacle_pos_.resize(obstacle_.size());
  obstacle_neg_.resize(obstacle_.size());
  for (size_t i = 0; i < obstacle_.size(); ++i) {
    obstacle_pos_[i] = obstacle_[i] ? 1.0f : 0.0f;
    obstacle_neg_[i] = obstacle_[i] ? -1.0f : 0.0f;
  }
}

}  // namespace srmt::env

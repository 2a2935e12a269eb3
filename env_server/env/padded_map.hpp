// POGEMA's padded map: the grid surrounded by r cells on each side, of which only the ring at
// offset r-1 is obstacle (empty_outside), so observation windows never leave the array.
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

class PaddedMap {
 public:
  PaddedMap(const Grid& grid, int obs_radius);

  int radius() const { return r_; }
  int rows() const { return rows_; }  // inner rows + 2r
  int cols() const { return cols_; }  // inner cols + 2r
  int size() const { return rows_ * cols_; }
  int Pad(Pos p) const { return (p.r + r_) * cols_ + (p.c + r_); }
  Pos Unpad(int cell) const { return {cell / cols_ - r_, cell % cols_ - r_}; }
  // Index change of each action on the padded map.
  int delta(int action) const { return delta_[action]; }
  bool IsObstacle(int cell) const { return obstacle_[cell] != 0; }
  // Unpadded grid index of a padded cell, -1 outside the inner map.
  int32_t inner(int cell) const { return inner_[cell]; }

  const std::vector<uint8_t>& obstacle() const { return obstacle_; }
  const std::vector<float>& obstacle_positive() const { return obstacle_pos_; }  // 1 obstacle
  const std::vector<float>& obstacle_negative() const { return obstacle_neg_; }  // -1 obstacle

 private:
  int r_, rows_, cols_;
  int delta_[kNumActions];
  std::vector<uint8_t> obstacle_;
  std::vector<float> obstacle_pos_;
  std::vector<float> obstacle_neg_;
  std::vector<int32_t> inner_;
};

}  // namespace srmt::env

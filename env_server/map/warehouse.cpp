// Warehouse generation.
#include "env_server/map/warehouse.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace srmt::env {

Grid GenerateWarehouse(const WarehouseConfig& cfg) {
  if (cfg.wall_width <= 0 || cfg.wall_height <= 0 || cfg.walls_in_row <= 0 || cfg.walls_rows <= 0 ||
      cfg.bottom_gap <= 0 || cfg.horizontal_gap < 0 || cfg.vertical_gap <= 0) {
    throw std::invalid_argument("warehouse sizes must be positive (horizontal_gap >= 0)");
  }
  if (cfg.vertical_gap == 1) {
    throw std::invalid_argument("warehouse vertical_gap must not be 1: no free row for targets");
  }
  const int height = cfg.vertical_gap * (cfg.walls_rows + 1) + cfg.wall_height * cfg.walls_rows;
  const int width = cfg.bottom_gap * 2 + cfg.wall_width * cfg.walls_in_row +
                    cfg.horizontal_gap * (cfg.walls_in_row - 1);
  std::vector<std::string> rows(size_t(height), std::string(size_t(width), '.'));
  for (int wr = 0; wr < cfg.walls_rows; ++wr) {
    const int r0 = cfg.vertical_gap * (wr + 1) + cfg.wall_height * wr;
    for (int wc = 0; wc < cfg.walls_in_row; ++wc) {
      const int c0 = cfg.bottom_gap + wc * (cfg.wall_width + cfg.horizontal_gap);
      for (int r = r0; r < r0 + cfg.wall_height; ++r) {
        for (int c = c0; c < c0 + cfg.wall_width; ++c) rows[r][c] = '#';
      }
    }
  }
  auto wall = [&](int r, int c) { return r >= 0 && r < height && rows[r][c] == '#'; };
  std::vector<std::string> marked = rows;
  for (int r = 1; r + 1 < height; ++r) {
    if (r % 3 == 0) continue;
    for (int c = 0; c < width; ++c) {
      const bool side = c < cfg.bottom_gap - 1 || c >= width - cfg.bottom_gap + 1;
      if (side && rows[r][c] == '.') marked[r][c] = '@';
    }
  }
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      if (rows[r][c] == '#') continue;
      const bool target =
          cfg.vertical_gap == 2 ? (r > 0 && wall(r - 1, c)) : (wall(r - 1, c) || wall(r + 1, c));
      if (target) marked[r][c] = '$';  // a goal cell is a goal only, even on a side column
    }
  }
  // The toolbox writes every other free cell as '!': free, but neither a start nor a goal.
  std::string text;
  for (std::string& row : marked) {
    for (char& ch : row) ch = ch == '.' ? '!' : ch;
    text += row + '\n';
  }
  return Grid::FromString(text);
}

}  // namespace srmt::env

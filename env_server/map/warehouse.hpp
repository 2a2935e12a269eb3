// Warehouse maps with start and target markers, like pogema-toolbox's warehouse generator.
#pragma once

#include "env_server/map/grid.hpp"

namespace srmt::env {

struct WarehouseConfig {
  int wall_width = 5;  // shelf size in cells
  int wall_height = 2;
  int walls_in_row = 5;
  int walls_rows = 5;
  int bottom_gap = 5;  // free columns left and right of the shelves
  int horizontal_gap = 1;
  int vertical_gap = 3;
};

// Rows of shelf blocks; height = vertical_gap * (walls_rows + 1) + wall_height * walls_rows,
// width = 2 * bottom_gap + wall_width * walls_in_row + horizontal_gap * (walls_in_row - 1).
// As in the toolbox's WFI instances (generate_wfi_warehouse), possible starts ('@',
// Grid::possible_agents_xy) fill the side columns except every third row, possible goals ('$',
// Grid::possible_targets_xy) are the free cells next to a shelf (only above one when
// vertical_gap == 2), and every other free cell is '!' (neither). Throws std::invalid_argument
// on non-positive sizes or vertical_gap == 1 (no room for targets).
Grid GenerateWarehouse(const WarehouseConfig& config = {});

}  // namespace srmt::env

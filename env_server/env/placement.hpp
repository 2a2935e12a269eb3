// Seeded start/goal generation when a config gives none, as POGEMA generates them, random
// streams included: the benchmark's episode for (map, num_agents, seed).
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/components.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct Placement {
  std::vector<Pos> starts;
  std::vector<Pos> targets;
  // The map's possible_targets_xy in the order POGEMA leaves them after its placement shuffle:
  // lifelong goals are then drawn from this list. Empty unless UsesPossiblePositions(grid).
  std::vector<Pos> possible_targets;
};

// POGEMA draws from the map's '@'/'$' lists when both are non-empty (the map string had a
// '@', '$' or '!'), else from the connected components.
bool UsesPossiblePositions(const Grid& grid);

// With possible positions (generate_from_possible_positions): np.random.default_rng(seed)
// shuffles possible_agents_xy, then possible_targets_xy, and agent i takes the i-th of each.
// Otherwise (generate_positions_and_targets_fast): default_rng(seed) shuffles the free cells in
// row-major order, then a walk over them makes a cell the goal of its component's latest open
// request, or else, while starts are missing and its component still has two unreserved cells,
// a start that opens a request. Throws std::invalid_argument when the map cannot hold
// num_agents start/goal pairs.
Placement GeneratePlacement(const Grid& grid, const Components& components, int num_agents,
                            uint64_t seed);

}  // namespace srmt::env

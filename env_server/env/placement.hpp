// Seeded start/goal generation when a config gives none, following POGEMA's
// generate_positions_and_targets_fast (shuffle all free cells, pair cells of one component).
#pragma once

#include <cstdint>
#include <vector>

#include "env_server/map/components.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct Placement {
  std::vector<Pos> starts;
  std::vector<Pos> targets;
};

// Shuffles the free cells with Rng(seed) (Fisher-Yates), then walks them: a cell answers the
// latest open request of its component as a goal, or else, while starts are missing and its
// component still has two unreserved cells, becomes a start and opens a request. Throws
// std::invalid_argument when the map cannot hold num_agents start/goal pairs.
Placement GeneratePlacement(const Grid& grid, const Components& components, int num_agents,
                            uint64_t seed);

}  // namespace srmt::env

// POGEMA's three collision systems on padded cell indices, with scratch space reused across
// steps so that a step allocates nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "env_server/env/env_config.hpp"
#include "env_server/env/padded_map.hpp"

namespace srmt::env {

class CollisionResolver {
 public:
  CollisionResolver(CollisionSystem system, int num_cells, int num_agents);

  // Moves the active agents by `actions` (range-checked by the caller), updating `positions`
  // (padded cells) in place. `occupancy` (padded map, 1 where an active agent stands) must match
  // the active positions on entry and does on exit, also through follow chains and rotations.
  //  - priority: agents move one by one in index order against live occupancy.
  //  - block_both: a move succeeds only into a cell nobody else targets and nobody stands on.
  //  - soft: swaps revert to stay; then, in reverse index order, an agent whose target is claimed
  //    by more than one agent or is an obstacle reverts, cascading to the first agent that
  //    claimed its cell; then all move at once.
  void Apply(const PaddedMap& map, std::span<const int32_t> actions,
             std::span<const uint8_t> active, std::span<int32_t> positions,
             std::span<float> occupancy);

  CollisionSystem system() const { return system_; }

 private:
  void ApplyPriority(const PaddedMap& map, std::span<const int32_t> actions,
                     std::span<const uint8_t> active, std::span<int32_t> positions,
                     std::span<float> occupancy);
  void ApplyBlockBoth(const PaddedMap& map, std::span<const int32_t> actions,
                      std::span<const uint8_t> active, std::span<int32_t> positions,
                      std::span<float> occupancy);
  void ApplySoft(const PaddedMap& map, std::span<const int32_t> actions,
                 std::span<const uint8_t> active, std::span<int32_t> positions,
                 std::span<float> occupancy);

  // The ordered list of agents claiming one cell in soft resolution (POGEMA's used_cells
  // entry): at most the 4 neighbours and the owner.
  struct Claims {
    int32_t n = 0;
    int32_t ids[6];
  };
  Claims& ClaimsOf(int cell);
  void RemoveClaim(int cell, int agent);
  void AddClaim(int cell, int agent);

  CollisionSystem system_;
  std::vector<int32_t> slot_of_cell_;  // padded map -> index into claims_, -1 when unused
  std::vector<Claims> claims_;         // used slots this step
  std::vector<int32_t> touched_;       // cells whose slot_of_cell_ must be cleared
  std::vector<int32_t> owner_;         // padded map -> active agent standing there, -1 none
  std::vector<int32_t> targets_;       // (A) intended cell per agent
  std::vector<uint8_t> claim_count_;   // padded map, block_both
};

}  // namespace srmt::env

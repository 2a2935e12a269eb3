// The priority, block_both and soft collision systems.
#include "env_server/env/collision.hpp"

#include "common/util/check.hpp"

namespace srmt::env {

CollisionResolver::CollisionResolver(CollisionSystem system, int num_cells, int num_agents)
    : system_(system) {
  if (system_ == CollisionSystem::kSoft) {
    slot_of_cell_.assign(size_t(num_cells), -1);
    owner_.assign(size_t(num_cells), -1);
    claims_.reserve(size_t(2 * num_agents));
    touched_.reserve(size_t(2 * num_agents));
  }
  if (system_ == CollisionSystem::kBlockBoth) claim_count_.assign(size_t(num_cells), 0);
  targets_.assign(size_t(num_agents), 0);
}

void CollisionResolver::Apply(const PaddedMap& map, std::span<const int32_t> actions,
                              std::span<const uint8_t> active, std::span<int32_t> positions,
                              std::span<float> occupancy) {
  switch (system_) {
    case CollisionSystem::kPriority:
      ApplyPriority(map, actions, active, positions, occupancy);
      break;
    case CollisionSystem::kBlockBoth:
      ApplyBlockBoth(map, actions, active, positions, occupancy);
      break;
    case CollisionSystem::kSoft:
      ApplySoft(map, actions, active, positions, occupancy);
      break;
  }
}

void CollisionResolver::ApplyPriority(const PaddedMap& map, std::span<const int32_t> actions,
                                      std::span<const uint8_t> active, std::span<int32_t> positions,
                                      std::span<float> occupancy) {
  const size_t n = positions.size();
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const int from = positions[i];
    const int to = from + map.delta(actions[i]);
    // A stay "fails" on its own occupied cell, which leaves it in place as intended.
    if (!map.IsObstacle(to) && occupancy[size_t(to)] == 0.0f) {
      occupancy[size_t(from)] = 0.0f;
      occupancy[size_t(to)] = 1.0f;
      positions[i] = to;
    }
  }
}

void CollisionResolver::ApplyBlockBoth(const PaddedMap& map, std::span<const int32_t> actions,
                                       std::span<const uint8_t> active,
                                       std::span<int32_t> positions, std::span<float> occupancy) {
  const size_t n = positions.size();
  // A target is free to enter when exactly one agent claims it and nobody stands on it at the
  // start of the step (POGEMA marks every current cell 'blocked'). Nobody then enters a cell
  // someone leaves, so the moves never interact.
  constexpr uint8_t kBlocked = 2;
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    targets_[i] = positions[i] + map.delta(actions[i]);
    uint8_t& count = claim_count_[size_t(targets_[i])];
    if (count < kBlocked) ++count;
  }
  for (size_t i = 0; i < n; ++i) {
    if (active[i]) claim_count_[size_t(positions[i])] = kBlocked;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const int to = targets_[i];
    if (claim_count_[size_t(to)] == 1 && !map.IsObstacle(to)) {
      occupancy[size_t(positions[i])] = 0.0f;
      occupancy[size_t(to)] = 1.0f;
      claim_count_[size_t(positions[i])] = 0;
      positions[i] = to;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    claim_count_[size_t(targets_[i])] = 0;
    claim_count_[size_t(positions[i])] = 0;
  }
}

[[gnu::always_inline]] inline CollisionResolver::Claims& CollisionResolver::ClaimsOf(int cell) {
  int32_t& slot = slot_of_cell_[size_t(cell)];
  if (slot < 0) {
    slot = int32_t(claims_.size());
    claims_.emplace_back();
    touched_.push_back(cell);
  }
  return claims_[size_t(slot)];
}

[[gnu::always_inline]] inline void CollisionResolver::AddClaim(int cell, int agent) {
  Claims& c = ClaimsOf(cell);
  SRMT_DCHECK(c.n < 6);
  c.ids[c.n++] = agent;
}

void CollisionResolver::RemoveClaim(int cell, int agent) {
  Claims& c = ClaimsOf(cell);
  for (int k = 0; k < c.n; ++k) {
    if (c.ids[k] == agent) {
      for (int j = k + 1; j < c.n; ++j) c.ids[j - 1] = c.ids[j];
      --c.n;
      return;
    }
  }
  SRMT_DCHECK(false, "agent {} does not claim cell {}", agent, cell);
}

void CollisionResolver::ApplySoft(const PaddedMap& map, std::span<const int32_t> actions,
                                  std::span<const uint8_t> active, std::span<int32_t> positions,
                                  std::span<float> occupancy) {
  const int n = int(positions.size());
  // Claims in index order (POGEMA's used_cells), each agent on its intended cell.
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    targets_[i] = positions[i] + map.delta(actions[i]);
    owner_[size_t(positions[i])] = i;
    AddClaim(targets_[i], i);
  }
  // Swaps. POGEMA's used_edges bookkeeping reverts, in index order, only the lower-index agent
  // of a swapping pair here; the higher one then finds its target claimed twice below.
  for (int i = 0; i < n; ++i) {
    if (!active[i] || targets_[i] == positions[i]) continue;
    const int other = owner_[size_t(targets_[i])];
    if (other > i && targets_[other] == positions[i]) {
      RemoveClaim(targets_[i], i);
      AddClaim(positions[i], i);
      targets_[i] = positions[i];
    }
  }
  // Vertex conflicts and obstacles, in reverse index order against the live claims; a revert
  // sends the agent back to its own cell, and whoever claimed that cell first reverts in turn.
  for (int i = n - 1; i >= 0; --i) {
    if (!active[i]) continue;
    const int target = targets_[i];
    if (ClaimsOf(target).n <= 1 && !map.IsObstacle(target)) continue;
    int agent = i;
    int cell = target;
    while (true) {
      RemoveClaim(cell, agent);
      targets_[agent] = positions[agent];
      const int home = positions[agent];
      Claims& home_claims = ClaimsOf(home);
      if (home_claims.n > 0) {
        const int next = home_claims.ids[0];
        home_claims.ids[home_claims.n++] = agent;
        agent = next;
        cell = home;
      } else {
        home_claims.ids[home_claims.n++] = agent;
        break;
      }
    }
  }
  // All move at once; occupancy is rebuilt from the final positions so that a follower entering
  // a cell its leader vacates keeps its marker (POGEMA PR #51).
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    occupancy[size_t(positions[i])] = 0.0f;
    owner_[size_t(positions[i])] = -1;
  }
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    positions[i] = targets_[i];
    SRMT_DCHECK(occupancy[size_t(positions[i])] == 0.0f, "two agents end on cell {}", positions[i]);
    occupancy[size_t(positions[i])] = 1.0f;
  }
  for (int cell : touched_) slot_of_cell_[size_t(cell)] = -1;
  touched_.clear();
  claims_.clear();
}

}  // namespace srmt::env

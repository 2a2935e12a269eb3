// PIBT (Okumura et al., "Priority Inheritance with Backtracking for Iterative Multi-agent Path
// Finding") for lifelong MAPF: centralised, one step at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/util/rng.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/map/distance.hpp"

namespace srmt::env {

// Each step the agents are planned in decreasing priority; an agent takes the free neighbour
// (or its own cell) closest to its goal, and an agent standing in the chosen cell inherits the
// priority and must move away, backtracking when it cannot. Priority grows by one each step an
// agent is not on its goal and falls back to its initial tie-break value (index / A) when it
// arrives, so agents waiting longest go first.
//
// Plans are free of vertex and swap conflicts, and of moves the collision system would refuse:
// under `soft` an agent may follow into a cell being vacated (chains and rotations), under
// `priority` only when the agent in front moves earlier (a lower index), under `block_both`
// never. Every planned move is therefore executed by the environment as planned.
class PibtPolicy : public Policy {
 public:
  explicit PibtPolicy(uint64_t seed = 0, DistanceCache* cache = nullptr);
  void Reset(uint64_t seed) override;
  void Act(const PolicyInput& in, std::span<int32_t> actions) override;

  // CS-PIBT (Veerapaneni et al., ICAPS 2024): for the next Act only, each agent tries its
  // moves in decreasing `scores` (A x num_actions, e.g. a policy's logits, its chosen action
  // highest) instead of closest-to-goal first; ties go to the closer cell, then as usual.
  // The plan stays free of the conflicts above; priorities and pushes are PIBT's.
  void SetPreferences(std::span<const float> scores, int num_actions);

  // The cells chosen by the last Act, row-major indices of the unpadded map (A).
  const std::vector<int32_t>& planned() const { return next_; }

 private:
  bool Plan(int agent, int parent);
  bool MayEnter(int agent, int occupant) const;

  // How many of agent's actions rank before `action` in preferences_ (0 without them).
  uint64_t PreferenceRank(int agent, int action) const;

  DistanceCache* cache_;
  util::Rng rng_;
  std::vector<float> preferences_;  // (A x kNumActions) for the next Act; empty: none
  // Per episode
  std::vector<double> priority_;                              // (A)
  std::vector<Pos> last_target_;                              // (A)
  std::vector<std::shared_ptr<const DistanceField>> fields_;  // (A) per current target
  // Per step
  const Grid* grid_ = nullptr;
  CollisionSystem collisions_ = CollisionSystem::kSoft;
  std::vector<int32_t> now_;            // (A) current cell
  std::vector<int32_t> next_;           // (A) planned cell, -1 while unplanned
  std::vector<int32_t> occupied_now_;   // (cells) agent standing there, -1
  std::vector<int32_t> occupied_next_;  // (cells) agent that reserved it, -1
  std::vector<int32_t> order_;          // (A)
};

}  // namespace srmt::env

// PIBT for lifelong MAPF.
#include "env_server/env/pibt.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include "common/util/check.hpp"

namespace srmt::env {

PibtPolicy::PibtPolicy(uint64_t seed, DistanceCache* cache)
    : cache_(cache != nullptr ? cache : &DistanceCache::Global()), rng_(seed) {}

void PibtPolicy::Reset(uint64_t seed) {
  rng_.Seed(util::DeriveSeed(seed, 0x70696274));  // "pibt"
  priority_.clear();
  last_target_.clear();
  fields_.clear();
}

bool PibtPolicy::MayEnter(int agent, int occupant) const {
  switch (collisions_) {
    case CollisionSystem::kSoft:
      return true;
    case CollisionSystem::kPriority:
      // Agents move one by one in index order: the cell is empty by then only when its occupant
      // moved before this agent.
      return occupant < agent;
    case CollisionSystem::kBlockBoth:
      return false;  // no agent may enter any agent's current cell
  }
  return false;
}

void PibtPolicy::SetPreferences(std::span<const float> scores, int num_actions) {
  SRMT_CHECK_EQ(num_actions, kNumActions);
  preferences_.assign(scores.begin(), scores.end());
}

uint64_t PibtPolicy::PreferenceRank(int agent, int action) const {
  if (preferences_.empty()) return 0;
  const float* s = preferences_.data() + size_t(agent) * kNumActions;
  uint64_t rank = 0;
  for (int b = 0; b < kNumActions; ++b)
    rank += s[b] > s[action] || (s[b] == s[action] && b < action);
  return rank;
}

bool PibtPolicy::Plan(int agent, int parent) {
  const Grid& grid = *grid_;
  const int here = now_[size_t(agent)];
  const Pos p = grid.At(here);
  const DistanceField& field = *fields_[size_t(agent)];
  // Candidates: the four neighbours and staying, closest to the goal first.
  std::array<std::pair<uint64_t, int32_t>, kNumActions> cand{};
  int n = 0;
  for (int a = 0; a < kNumActions; ++a) {
    const Pos q = Move(p, a);
    if (!grid.IsFree(q)) continue;
    const int32_t d = field.At(q);
    // Unreachable cells (another component) sort last; among equally close cells an empty one
    // before one that holds an agent (fewer pushes), then at random.
    const uint64_t dist = std::min<uint64_t>(d < 0 ? uint64_t(grid.size()) + 1 : uint64_t(d),
                                             (uint64_t(1) << 28) - 1);
    const int32_t cell = grid.Index(q);
    const uint64_t held = occupied_now_[size_t(cell)] != -1 && cell != here ? 1 : 0;
    cand[size_t(n++)] = {(PreferenceRank(agent, a) << 60) | (dist << 32) | (held << 31) |
                             (rng_.Next() & 0x7fffffffu),
                         cell};
  }
  for (int a = 1; a < n; ++a) {  // insertion sort of at most five
    for (int b = a; b > 0 && cand[size_t(b)] < cand[size_t(b - 1)]; --b) {
      std::swap(cand[size_t(b)], cand[size_t(b - 1)]);
    }
  }
  for (int k = 0; k < n; ++k) {
    const int32_t v = cand[size_t(k)].second;
    if (occupied_next_[size_t(v)] != -1) continue;
    if (parent != -1 && v == now_[size_t(parent)]) continue;  // would swap with the parent
    const int32_t occupant = occupied_now_[size_t(v)];
    if (occupant != -1 && occupant != agent && !MayEnter(agent, occupant)) continue;
    occupied_next_[size_t(v)] = agent;
    next_[size_t(agent)] = v;
    if (occupant != -1 && occupant != agent && next_[size_t(occupant)] == -1) {
      if (!Plan(occupant, agent)) continue;  // it stayed: its cell is now reserved by it
    }
    return true;
  }
  // No move: stay. A parent that reserved this cell sees the failure and moves on.
  occupied_next_[size_t(here)] = agent;
  next_[size_t(agent)] = here;
  return false;
}

void PibtPolicy::Act(const PolicyInput& in, std::span<int32_t> actions) {
  const Grid& grid = in.grid;
  const size_t n = in.positions.size();
  SRMT_CHECK(preferences_.empty() || preferences_.size() == n * kNumActions,
             "CS-PIBT preferences for {} agents, the step has {}",
             preferences_.size() / kNumActions, n);
  grid_ = &grid;
  collisions_ = in.collision_system;
  if (priority_.size() != n) {
    priority_.resize(n);
    for (size_t i = 0; i < n; ++i) priority_[i] = double(i) / double(n);
    last_target_.assign(n, Pos{-1, -1});
    fields_.assign(n, nullptr);
  }
  occupied_now_.assign(size_t(grid.size()), -1);
  occupied_next_.assign(size_t(grid.size()), -1);
  now_.resize(n);
  next_.assign(n, -1);
  order_.clear();
  for (size_t i = 0; i < n; ++i) {
    now_[i] = grid.Index(in.positions[i]);
    if (!in.active[i]) {
      // Inactive agents (finished under on_target=finish) are not on the map.
      next_[i] = now_[i];
      continue;
    }
    occupied_now_[size_t(now_[i])] = int32_t(i);
    if (!fields_[i] || fields_[i]->goal() != in.targets[i]) {
      fields_[i] = cache_->Get(grid, in.targets[i]);
    }
    // A new goal (reached the old one last step) drops the agent back to its initial priority.
    if (last_target_[i] != in.targets[i]) {
      if (last_target_[i].r >= 0) priority_[i] = double(i) / double(n);
      last_target_[i] = in.targets[i];
    }
    if (in.positions[i] == in.targets[i]) {
      priority_[i] = double(i) / double(n);
    } else {
      priority_[i] += 1.0;
    }
    order_.push_back(int32_t(i));
  }
  std::stable_sort(order_.begin(), order_.end(), [&](int32_t a, int32_t b) {
    return priority_[size_t(a)] > priority_[size_t(b)];
  });
  for (int32_t i : order_) {
    if (next_[size_t(i)] == -1) Plan(i, -1);
  }
  preferences_.clear();  // for one Act only
  for (size_t i = 0; i < n; ++i) {
    actions[i] = 0;
    if (!in.active[i]) continue;
    actions[i] = ActionBetween(in.positions[i], grid.At(next_[i]));
  }
}

}  // namespace srmt::env

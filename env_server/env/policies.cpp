// The shortest-path and random baselines.
#include "env_server/env/policies.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <stdexcept>

#include "env_server/env/environment.hpp"
#include "env_server/env/follower_planner.hpp"
#include "env_server/env/path.hpp"
#include "env_server/env/pibt.hpp"

namespace srmt::env {

PolicyInput PolicyView::Read(const Environment& env) {
  const int n = env.num_agents();
  positions_.resize(size_t(n));
  targets_.resize(size_t(n));
  active_.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    positions_[size_t(i)] = env.position(i);
    targets_[size_t(i)] = env.target(i);
    active_[size_t(i)] = env.is_active(i) ? 1 : 0;
  }
  return PolicyInput{env.grid(), positions_, targets_, active_, env.config().collision_system,
                     env.obs_radius()};
}

ShortestPathPolicy::ShortestPathPolicy(DistanceCache* cache)
    : cache_(cache != nullptr ? cache : &DistanceCache::Global()) {}

void ShortestPathPolicy::Reset(uint64_t /*seed*/) { fields_.clear(); }

void ShortestPathPolicy::Act(const PolicyInput& in, std::span<int32_t> actions) {
  const size_t n = in.positions.size();
  fields_.resize(n);
  planned_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    actions[i] = 0;
    planned_[i] = in.positions[i];
    if (!in.active[i]) continue;
    if (!fields_[i] || fields_[i]->goal() != in.targets[i]) {
      fields_[i] = cache_->Get(in.grid, in.targets[i]);
    }
    actions[i] = FirstPathAction(in.grid, *fields_[i], in.positions[i]);
    planned_[i] = Move(in.positions[i], actions[i]);
  }
  // Colliding plans (one target cell, or a swap) make every agent involved stay. Quadratic in A,
  // which is fine for the few-agent tasks this baseline is for.
  std::vector<uint8_t> stay(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!in.active[i]) continue;
    for (size_t j = i + 1; j < n; ++j) {
      if (!in.active[j]) continue;
      const bool same_cell = planned_[i] == planned_[j];
      const bool swap = planned_[i] == in.positions[j] && planned_[j] == in.positions[i];
      if (same_cell || swap) stay[i] = stay[j] = 1;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (stay[i]) actions[i] = 0;
  }
}

void RandomPolicy::Act(const PolicyInput& in, std::span<int32_t> actions) {
  for (size_t i = 0; i < in.positions.size(); ++i) {
    const int32_t a = int32_t(rng_.Below(kNumActions));  // drawn for every agent: stable stream
    actions[i] = in.active[i] ? a : 0;
  }
}

const std::vector<std::string>& BaselinePolicyNames() {
  static const std::vector<std::string> names = {"shortest-path", "random", "pibt",
                                                 "follower-planner"};
  return names;
}

std::unique_ptr<Policy> MakePolicy(std::string_view name, uint64_t seed, DistanceCache* cache) {
  if (name == "shortest-path") return std::make_unique<ShortestPathPolicy>(cache);
  if (name == "random") return std::make_unique<RandomPolicy>(seed);
  if (name == "pibt") return std::make_unique<PibtPolicy>(seed, cache);
  if (name == "follower-planner") return std::make_unique<FollowerPlannerPolicy>(seed);
  throw std::invalid_argument(fmt::format("unknown policy '{}' (expected {})", name,
                                          fmt::join(BaselinePolicyNames(), "|")));
}

}  // namespace srmt::env

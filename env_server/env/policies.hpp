// Baseline policies behind a tiny interface: positions, targets and the grid in, actions out.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/util/rng.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/map/distance.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct PolicyInput {
  const Grid& grid;                 // unpadded map
  std::span<const Pos> positions;   // (A)
  std::span<const Pos> targets;     // (A)
  std::span<const uint8_t> active;  // (A) inactive agents get action 0
  // What a planner must respect (PIBT) and how far an agent sees (the Follower planner).
  CollisionSystem collision_system = CollisionSystem::kSoft;
  int obs_radius = 5;
};

class Environment;

// The PolicyInput of an environment's current state, read into buffers reused across steps.
class PolicyView {
 public:
  PolicyInput Read(const Environment& env);

 private:
  std::vector<Pos> positions_, targets_;
  std::vector<uint8_t> active_;
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual void Reset(uint64_t seed) = 0;
  // Writes one action (0..4) per agent into `actions` (A).
  virtual void Act(const PolicyInput& in, std::span<int32_t> actions) = 0;
};

// The paper's Bottleneck strategy: every agent takes the first move of its shortest path
// (tie-break kPathTieBreak); when planned moves collide (two agents aiming at one cell, or two
// swapping cells) the colliding agents stay instead.
class ShortestPathPolicy : public Policy {
 public:
  explicit ShortestPathPolicy(DistanceCache* cache = nullptr);
  void Reset(uint64_t seed) override;
  void Act(const PolicyInput& in, std::span<int32_t> actions) override;

 private:
  DistanceCache* cache_;
  std::vector<std::shared_ptr<const DistanceField>> fields_;  // (A) per current target
  std::vector<Pos> planned_;                                  // (A)
};

// Uniform actions from a seeded xoshiro stream.
class RandomPolicy : public Policy {
 public:
  explicit RandomPolicy(uint64_t seed = 0) : rng_(seed) {}
  void Reset(uint64_t seed) override { rng_.Seed(seed); }
  void Act(const PolicyInput& in, std::span<int32_t> actions) override;

 private:
  util::Rng rng_;
};

// The baselines by name, for command lines: "shortest-path", "random", "pibt",
// "follower-planner".
const std::vector<std::string>& BaselinePolicyNames();

// One of BaselinePolicyNames(); throws std::invalid_argument naming the value otherwise.
std::unique_ptr<Policy> MakePolicy(std::string_view name, uint64_t seed = 0,
                                   DistanceCache* cache = nullptr);

}  // namespace srmt::env

// Follower's Heuristic Path Decider (Skrynnik et al., "Learn to Follow"; learn-to-follow
// follower_cpp/planner.h): each agent plans on the global obstacle map with A*, where entering a
// cell costs its static penalty plus how many times the agent has seen other agents there.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/util/rng.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/map/grid.hpp"
#include "env_server/map/penalty_map.hpp"

namespace srmt::env {

// One agent's planner. Cells are row-major indices of the unpadded grid.
class FollowerPlanner {
 public:
  // For maps of `grid`'s size; `penalties` (of that map) may be null when options.static_cost is
  // off. The map itself is passed to every Update, so the planner holds no reference to it.
  FollowerPlanner(const Grid& grid, std::shared_ptr<const PenaltyMap> penalties,
                  FollowerPlannerOptions options);

  // One step as Follower's wrapper does it: a new goal resets the counts (reset_dynamic_cost)
  // and recomputes the heuristic; every cell in `seen_agents` (cells where the agent sees another
  // agent this step, itself excluded) gains 1; then the path is planned again from scratch.
  // An agent standing on its goal keeps its previous path and counts (Follower skips it).
  void Update(const Grid& grid, Pos position, Pos goal, std::span<const int32_t> seen_agents);

  // Cells from the agent's own cell to the goal, both included; empty on the goal or when the
  // goal is unreachable.
  const std::vector<int32_t>& path() const { return path_; }
  // The next cell of the path, or -1 when there is none.
  int32_t next_cell() const { return path_.size() >= 2 ? path_[1] : -1; }
  // Counts of agents seen per cell since the last reset (the dynamic cost).
  const std::vector<float>& occupations() const { return occupations_; }
  // The heuristic for the current goal: a Dijkstra from the goal in which stepping from a cell
  // into a neighbour n costs n's step cost without the dynamic part. As in Follower's
  // update_h_values, h(n) counts n's own penalty and not the goal's.
  const std::vector<float>& heuristic() const { return h_; }
  // The step cost of entering a cell now.
  float StepCost(int32_t cell) const;

 private:
  void ComputeHeuristic(const Grid& grid, int32_t goal);
  void Plan(const Grid& grid, int32_t start, int32_t goal);

  std::shared_ptr<const PenaltyMap> penalties_;
  FollowerPlannerOptions options_;
  int32_t goal_ = -1;
  std::vector<float> occupations_;  // (cells)
  std::vector<float> h_;            // (cells)
  std::vector<int32_t> path_;
  // A* state, valid where stamp_ == search_: no clearing of the whole grid per search.
  std::vector<float> g_;
  std::vector<int32_t> parent_;
  std::vector<uint32_t> stamp_;
  uint32_t search_ = 0;
};

// One planner per agent of an episode, stepped together as Follower's wrapper does it; the
// shared mechanism of the follower-planner baseline and of SRMT-FlwrPlan's observations.
class FollowerPlannerSet {
 public:
  // A new episode of `num_agents` agents on `grid` (penalties from PenaltyMapCache::Global()).
  void Reset(const Grid& grid, int num_agents, FollowerPlannerOptions options);
  // One step: every active agent not on its goal counts the other active agents within
  // Chebyshev distance `radius` and plans again (Update). Positions, targets: unpadded (A).
  void Update(const Grid& grid, std::span<const Pos> positions, std::span<const Pos> targets,
              std::span<const uint8_t> active, int radius);
  const FollowerPlanner& operator[](int agent) const { return planners_[size_t(agent)]; }
  size_t size() const { return planners_.size(); }

 private:
  std::vector<FollowerPlanner> planners_;  // (A)
  std::vector<int32_t> occupant_;          // (cells) active agent standing there, or -1
  std::vector<int32_t> seen_;
};

// Follower's planner alone as a decentralised baseline: every agent plans from its own view
// (the global obstacles, the agents within its observation radius) and steps to the next cell of
// its path; a uniformly random action when it has no path; stay on its goal.
class FollowerPlannerPolicy : public Policy {
 public:
  explicit FollowerPlannerPolicy(uint64_t seed = 0, FollowerPlannerOptions options = {});
  void Reset(uint64_t seed) override;
  void Act(const PolicyInput& in, std::span<int32_t> actions) override;
  const FollowerPlanner& planner(int agent) const { return planners_[agent]; }

 private:
  FollowerPlannerOptions options_;
  util::Rng rng_;
  FollowerPlannerSet planners_;
};

// The cells within Chebyshev distance `radius` of `position` where `occupant` (cells -> agent
// index or -1) holds an agent other than `self`, appended to `out` (cleared first).
void SeenAgents(const Grid& grid, std::span<const int32_t> occupant, Pos position, int self,
                int radius, std::vector<int32_t>& out);

}  // namespace srmt::env

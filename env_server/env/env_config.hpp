// The environment spec: POGEMA's GridConfig as a plain struct with its defaults, plus the
// SRMT observation and reward choices, and the validation that rejects bad values by name.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// How simultaneous moves into the same cell (or through each other) are resolved.
enum class CollisionSystem { kPriority, kBlockBoth, kSoft };
// What happens when an agent stands on its goal.
enum class OnTarget { kFinish, kNothing, kRestart };
// What the agents see: POGEMA's 3-channel default or the SRMT/Follower preprocessing.
enum class ObservationType { kDefault, kSrmt };
// Per-step reward shaping (paper Table 2, plus the lifelong path-following reward).
enum class RewardType {
  kSparse,
  kDense,
  kDirectional,
  kDirectionalNegative,
  kMovingNegative,
  kLifelongPath
};

// Whose episodes: POGEMA 1.3.0 (which made the benchmark's published results) or 2.0. They
// differ in one draw: a lifelong goal drawn from the agent's component onto the agent's own
// cell is drawn again in 2.0 and kept in 1.3 (the agent then stands on its goal at once).
enum class PogemaVersion { k1_3, k2_0 };

// Which planner draws the SRMT observation's path channel and judges the path rewards:
// shortest paths (BFS, the reference) or Follower's planner (SRMT-FlwrPlan).
enum class PathPlanner { kShortest, kFollower };

// Follower's planner switches (all on in Follower; learn-to-follow's ablations turn them off).
struct FollowerPlannerOptions {
  bool static_cost = true;         // step cost = the cell's PenaltyMap value (else 1)
  bool dynamic_cost = true;        // plus the count of agents seen in the cell
  bool reset_dynamic_cost = true;  // counts start again from 0 on a new goal
  friend bool operator==(const FollowerPlannerOptions&, const FollowerPlannerOptions&) = default;
};

// Parse POGEMA's spellings ("priority", "block_both", "soft", ...); throw std::invalid_argument
// naming `key` and the bad value.
CollisionSystem ParseCollisionSystem(std::string_view value,
                                     std::string_view key = "collision_system");
OnTarget ParseOnTarget(std::string_view value, std::string_view key = "on_target");
ObservationType ParseObservationType(std::string_view value,
                                     std::string_view key = "observation_type");
RewardType ParseRewardType(std::string_view value, std::string_view key = "reward_type");
PathPlanner ParsePathPlanner(std::string_view value, std::string_view key = "path_planner");
PogemaVersion ParsePogemaVersion(std::string_view value, std::string_view key = "pogema_version");
std::string_view ToString(CollisionSystem v);
std::string_view ToString(OnTarget v);
std::string_view ToString(ObservationType v);
std::string_view ToString(RewardType v);
std::string_view ToString(PathPlanner v);
std::string_view ToString(PogemaVersion v);

struct EnvConfig {
  int obs_radius = 5;
  CollisionSystem collision_system = CollisionSystem::kPriority;
  OnTarget on_target = OnTarget::kFinish;
  int max_episode_steps = 64;
  uint64_t seed = 0;
  // 0: inferred, len(agents_xy) when given, else 1 (POGEMA). With agents_xy given, a smaller
  // positive value keeps the first num_agents agents.
  int num_agents = 0;
  // Starts as (row, col) on the unpadded map; empty: generated from the seed exactly as POGEMA
  // generates them (env_server/env/placement.hpp), or taken from the map's letters.
  std::vector<Pos> agents_xy;
  // Per agent either one goal or a goal sequence (lifelong runs: each reached goal is replaced by
  // the next one, cycling when used up). Under finish/nothing only the first goal is used. Under
  // restart with one goal per agent, later goals are drawn from the agent's component.
  std::vector<std::vector<Pos>> targets_xy;
  ObservationType observation_type = ObservationType::kDefault;
  RewardType reward_type = RewardType::kSparse;
  // kFollower: the path channel is Follower's planned path (from the agent's own cell until it
  // leaves the window) and a path reward is paid for reaching the previous step's next path cell.
  PathPlanner path_planner = PathPlanner::kShortest;
  FollowerPlannerOptions follower;
  PogemaVersion pogema_version = PogemaVersion::k2_0;
  // The obs_radius of the POGEMA environment whose episode this is, when a policy with another
  // view runs it (0: obs_radius). POGEMA's goal draw from possible targets compares the drawn
  // cell with the agent's position padded by it (environment.cpp), so the episode depends on it.
  int episode_obs_radius = 0;
  int EpisodeObsRadius() const { return episode_obs_radius > 0 ? episode_obs_radius : obs_radius; }

  int window() const { return 2 * obs_radius + 1; }
  // Agents after inference (see num_agents).
  int ResolvedNumAgents() const;
  // Throws std::invalid_argument naming the key and value of the first problem: radius < 1,
  // max_episode_steps < 1, starts/goals outside the map or on obstacles, duplicate starts, goal
  // count mismatch, only one of agents_xy/targets_xy given, a lifelong agent alone in its
  // component. Goals unreachable from the start are accepted, as POGEMA accepts them.
  void Validate(const Grid& grid) const;
};

}  // namespace srmt::env

// One POGEMA-compatible environment (envpool style: a spec plus a class with Reset/Step) that
// writes observations, rewards and flags into caller-owned buffers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/util/numpy_random.hpp"
#include "env_server/env/collision.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/env/follower_planner.hpp"
#include "env_server/env/metrics.hpp"
#include "env_server/env/padded_map.hpp"
#include "env_server/map/components.hpp"
#include "env_server/map/distance.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

inline constexpr int kObsChannels = 3;

// Views of the buffers one environment writes on Reset/Step. A agents, m = 2 * obs_radius + 1.
struct StepOutput {
  std::span<float> observations;  // (A,3,m,m)
  std::span<float> rewards;       // (A)
  std::span<uint8_t> terminated;  // (A) POGEMA's terminated flags
  std::span<uint8_t> truncated;   // (A) all set on the step that reaches max_episode_steps
  std::span<uint8_t> active;      // (A) 0 once an agent has finished under on_target=finish
};

// Owning buffers for a single environment (tests, the replay command); pools own theirs.
struct EnvBuffers {
  EnvBuffers(int num_agents, int obs_radius);
  StepOutput view();
  int num_agents;
  int window;
  std::vector<float> observations;                     // (A,3,m,m)
  std::vector<float> rewards;                          // (A)
  std::vector<uint8_t> terminated, truncated, active;  // (A)
  // Agent i's observation, (3,m,m).
  std::span<const float> obs(int agent) const;
};

class Environment {
 public:
  // Validates `config` against `grid` (std::invalid_argument naming the key). Distance fields come
  // from `cache` (the process-wide one when null); it must outlive the environment.
  Environment(Grid grid, EnvConfig config, DistanceCache* cache = nullptr);

  // Starts an episode with config().seed, or with `seed` (which then becomes the episode seed).
  void Reset(const StepOutput& out);
  void Reset(uint64_t seed, const StepOutput& out);
  // Applies one action per agent (0 stay, 1 up, 2 down, 3 left, 4 right; actions of inactive
  // agents are ignored). Throws std::invalid_argument on a wrong count or an out-of-range action,
  // and std::logic_error when called before Reset or after the episode ended.
  void Step(std::span<const int32_t> actions, const StepOutput& out);

  int num_agents() const { return num_agents_; }
  int obs_radius() const { return config_.obs_radius; }
  int window() const { return config_.window(); }
  size_t obs_floats_per_agent() const { return size_t(kObsChannels) * window() * window(); }
  const Grid& grid() const { return grid_; }
  const EnvConfig& config() const { return config_; }
  uint64_t episode_seed() const { return episode_seed_; }

  // Episode state (after Reset). Positions and targets are on the unpadded map.
  int elapsed_steps() const { return elapsed_steps_; }
  bool done() const { return done_; }
  Pos position(int agent) const { return padded_.Unpad(positions_[agent]); }
  Pos target(int agent) const { return padded_.Unpad(targets_[agent]); }
  bool is_active(int agent) const { return active_[agent] != 0; }
  std::vector<Pos> positions() const;
  std::vector<Pos> targets() const;
  // Distance-to-current-goal field of an agent (fetched from the cache on demand).
  std::shared_ptr<const DistanceField> goal_field(int agent);
  // POGEMA's padded map (its ring of obstacles around the grid) and where active agents stand
  // on it (1.0): what the observation windows are cut from.
  const PaddedMap& padded_map() const { return padded_; }
  const std::vector<float>& occupancy() const { return occupancy_; }
  // SRMT-FlwrPlan: agent's Follower planner (path_planner follower only).
  const FollowerPlanner& follower_planner(int agent) const { return planners_[agent]; }
  // Episode metrics; final once done().
  const rollout::EpisodeMetrics& metrics() const { return metrics_.result(); }
  // POGEMA 2.0's get_lifelong_targets_xy(ignore_borders=True): after Reset, each agent's goals
  // as this episode's goal draws hand them out, from the first goal on, until the Manhattan
  // lengths start -> goal -> goal ... reach max_episode_steps (what the benchmark's scenario
  // files hold). A given goal sequence is returned as it is; under finish/nothing the one goal.
  std::vector<std::vector<Pos>> LifelongTargets() const;

 private:
  void PlaceAgents();
  void SetTarget(int agent, int padded_cell);
  int NextTarget(int agent);
  // One lifelong goal draw for an agent standing on `here` (unpadded), as POGEMA draws it.
  Pos DrawGoal(util::NumpyGenerator& rng, Pos here) const;
  const DistanceField& Field(int agent);
  void WriteObservations(const StepOutput& out);
  void UpdatePlanners();
  void CheckOutput(const StepOutput& out) const;

  Grid grid_;
  EnvConfig config_;
  DistanceCache* cache_;
  uint64_t grid_hash_;  // grid_.Hash(), the distance cache's key
  PaddedMap padded_;
  Components components_;  // of the unpadded map, for goal sampling
  CollisionResolver resolver_;
  int num_agents_;
  bool needs_fields_;  // SRMT observation or a distance-based reward

  uint64_t episode_seed_ = 0;
  bool started_ = false;
  bool done_ = false;
  int elapsed_steps_ = 0;
  std::vector<int32_t> positions_;               // (A) padded cell indices
  std::vector<int32_t> initial_positions_;       // (A) padded, at reset
  std::vector<int32_t> targets_;                 // (A) padded cell indices
  std::vector<uint8_t> active_;                  // (A)
  std::vector<int32_t> goal_index_;              // (A) position in the agent's goal sequence
  std::vector<util::NumpyGenerator> goal_rngs_;  // (A) lifelong goal draws, POGEMA's per agent
  // Generated episodes on a map with '@'/'$' markers: the possible goals in the order the
  // placement shuffle left them, which lifelong goals are drawn from (as POGEMA draws them).
  std::vector<Pos> possible_targets_;
  std::vector<std::shared_ptr<const DistanceField>> fields_;  // (A) null until needed
  std::vector<int32_t> prev_positions_;                       // (A)
  std::vector<uint8_t> on_goal_;                              // (A) this step's POGEMA was_on_goal
  std::vector<float> occupancy_;                      // padded map: 1 where an active agent stands
  std::vector<float> target_marks_;                   // padded map: 1 where some agent's target is
  std::vector<int16_t> target_counts_;                // padded map: how many agents target the cell
  std::vector<std::vector<int32_t>> goal_sequences_;  // (A) padded goals, per episode
  MetricsTracker metrics_;
  // path_planner follower
  FollowerPlannerSet planners_;
  std::vector<Pos> unpadded_positions_, unpadded_targets_;  // (A) their input
};

}  // namespace srmt::env

// Episode metrics with POGEMA's definitions (wrappers/metrics.py), tracked step by step.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "env_server/env/env_config.hpp"

namespace srmt::env {

struct EpisodeMetrics {
  // finish: share of agents that ever reached their goal; nothing: share on their goals at the end.
  double isr = 0.0;
  double csr = 0.0;  // 1 when all agents did (as isr), else 0
  // Steps until each agent last reached its goal (and stayed there under nothing; finished under
  // finish), counting the final step for agents that never did; summed (SoC) and maximum.
  int64_t soc = 0;
  int makespan = 0;
  double ep_length = 0.0;  // POGEMA ep_length: mean of those costs (finish), steps (others)
  // Arrivals on a current goal: POGEMA's was_on_goal count under finish and restart; under
  // nothing, steps onto the goal (an agent standing on it counts once until it leaves).
  int64_t goals_reached = 0;
  double avg_throughput = 0.0;  // goals_reached / max_episode_steps (POGEMA lifelong metric)
  int steps = 0;                // steps taken in the episode
  bool final = false;           // set once the episode has ended
};

class MetricsTracker {
 public:
  void Reset(OnTarget on_target, int num_agents, int max_episode_steps);
  // One step: `on_goal` is POGEMA's was_on_goal (active and on the current goal after moving).
  void Record(std::span<const uint8_t> on_goal, bool finished);
  const EpisodeMetrics& result() const { return result_; }

 private:
  OnTarget on_target_ = OnTarget::kFinish;
  int num_agents_ = 0;
  int max_episode_steps_ = 0;
  int step_ = 0;
  std::vector<int32_t> solve_time_;  // -1 = none yet
  int64_t solved_ = 0;
  std::vector<uint8_t> last_on_goal_;
  EpisodeMetrics result_;
};

}  // namespace srmt::env

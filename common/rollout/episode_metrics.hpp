// One finished episode's metrics with POGEMA's definitions (wrappers/metrics.py): what the
// environment's MetricsTracker (env_server/env/metrics.hpp) computes, what actors report to
// the learner (EpisodeReports, the metrics topic) and what evaluations aggregate.
#pragma once

#include <cstdint>

namespace srmt::rollout {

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

}  // namespace srmt::rollout

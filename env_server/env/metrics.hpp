// Episode metrics with POGEMA's definitions (wrappers/metrics.py), tracked step by step.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/rollout/episode_metrics.hpp"
#include "env_server/env/env_config.hpp"

namespace srmt::env {

class MetricsTracker {
 public:
  void Reset(OnTarget on_target, int num_agents, int max_episode_steps);
  // One step: `on_goal` is POGEMA's was_on_goal (active and on the current goal after moving).
  void Record(std::span<const uint8_t> on_goal, bool finished);
  const rollout::EpisodeMetrics& result() const { return result_; }

 private:
  OnTarget on_target_ = OnTarget::kFinish;
  int num_agents_ = 0;
  int max_episode_steps_ = 0;
  int step_ = 0;
  std::vector<int32_t> solve_time_;  // -1 = none yet
  int64_t solved_ = 0;
  std::vector<uint8_t> last_on_goal_;
  rollout::EpisodeMetrics result_;
};

}  // namespace srmt::env

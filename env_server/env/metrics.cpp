// POGEMA's episode metrics: ISR/CSR/ep_length (finish), ISR/CSR/SoC/makespan (nothing), average
// throughput (restart), all filled for every mode where they have a meaning.
#include "env_server/env/metrics.hpp"

#include <algorithm>

namespace srmt::env {

void MetricsTracker::Reset(OnTarget on_target, int num_agents, int max_episode_steps) {
  on_target_ = on_target;
  num_agents_ = num_agents;
  max_episode_steps_ = max_episode_steps;
  step_ = 0;
  solve_time_.assign(size_t(num_agents), -1);
  last_on_goal_.assign(size_t(num_agents), 0);
  solved_ = 0;
  result_ = rollout::EpisodeMetrics{};
}

void MetricsTracker::Record(std::span<const uint8_t> on_goal, bool finished) {
  for (int i = 0; i < num_agents_; ++i) {
    const bool g = on_goal[size_t(i)] != 0;
    // An arrival: under finish/restart every on-goal step is one (the agent leaves or gets a new
    // goal); under nothing an agent may stand on its goal for many steps, so count entries.
    solved_ += (g && (on_target_ != OnTarget::kNothing || !last_on_goal_[size_t(i)])) ? 1 : 0;
    int32_t& t = solve_time_[size_t(i)];
    if (on_target_ == OnTarget::kNothing) {
      // The step from which the agent stays on its goal to the end (SumOfCostsAndMakespanMetric).
      if (t < 0 && (g || finished)) t = step_;
      if (!g && !finished) t = -1;
    } else if (t < 0 && (g || finished)) {
      t = step_;  // first arrival, or the last step (EpLengthMetric)
    }
    last_on_goal_[size_t(i)] = g ? 1 : 0;
  }
  ++step_;
  result_.steps = step_;
  result_.goals_reached = solved_;
  if (!finished) return;
  int64_t sum = 0;
  int32_t worst = 0;
  for (int32_t t : solve_time_) {
    sum += t;
    worst = std::max(worst, t);
  }
  const double n = double(num_agents_);
  result_.soc = sum + num_agents_;
  result_.makespan = worst + 1;
  if (on_target_ == OnTarget::kNothing) {
    int64_t on_goal_now = 0;
    for (uint8_t g : last_on_goal_) on_goal_now += g;
    result_.isr = double(on_goal_now) / n;
    result_.csr = on_goal_now == num_agents_ ? 1.0 : 0.0;
    result_.ep_length = double(step_);
  } else if (on_target_ == OnTarget::kFinish) {
    result_.isr = double(solved_) / n;
    result_.csr = solved_ == num_agents_ ? 1.0 : 0.0;
    result_.ep_length = double(sum) / n + 1.0;
  } else {
    result_.ep_length = double(step_);
  }
  result_.avg_throughput = double(solved_) / double(max_episode_steps_);
  result_.final = true;
}

}  // namespace srmt::env

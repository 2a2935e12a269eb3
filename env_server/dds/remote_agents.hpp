// The env server's side of decentralised execution: an EpisodePolicy whose actions come from
// agent processes over DDS. Per step it publishes one step input (the shared-memory snapshot:
// every agent's memory after the previous step, and the observations), then collects each
// agent's answer (memory and action) until a deadline, sending the step input again while
// answers are missing; an agent that did not answer in time stays in place for the step, keeps
// its last memory in the next snapshot and is counted as missed.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "common/transport/decentralised_channel.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

struct RemoteAgentsOptions {
  int hidden_size = 16;                      // H of the agents' model (memory vector width)
  std::chrono::milliseconds deadline{2000};  // per step, from observations out
  // The step topics are best effort (docs/decentralised.md): while answers are missing the
  // step input goes out again after `resend`, then after twice as long, ... (0: never). Agents
  // answer a step they have answered from their cached answer.
  std::chrono::milliseconds resend{50};
  int32_t env_id = 0;
  bool record_actions = false;  // keep every step's actions in stats().actions (tests)
};

struct RemoteAgentsStats {
  int64_t steps = 0;   // env steps served
  int64_t missed = 0;  // agent-steps without an action in time
  int64_t resent = 0;  // step inputs sent again (answers were missing after `resend`)
  std::vector<int64_t> missed_by_agent;
  std::vector<double> step_latency_us;  // observations out -> all actions in (complete steps)
  std::vector<int32_t> actions;         // with record_actions: each step's A actions, in order
};

class RemoteAgentsPolicy : public EpisodePolicy {
 public:
  RemoteAgentsPolicy(transport::EnvServerChannels& channels, RemoteAgentsOptions options);

  // Waits until agents 0..num_agents-1 have said hello (step -1); false after `timeout`.
  bool WaitForAgents(int num_agents, std::chrono::milliseconds timeout);

  void BeginEpisode(const Environment& env, uint64_t seed) override;
  void Act(const Environment& env, const StepOutput& obs, std::span<int32_t> actions) override;

  const RemoteAgentsStats& stats() const { return stats_; }
  int64_t episode() const { return episode_; }
  int32_t step() const { return step_; }
  // Called before each step's observations go out (tests kill an agent here).
  std::function<void(int64_t episode, int32_t step)> on_step;

 private:
  transport::EnvServerChannels& channels_;
  RemoteAgentsOptions options_;
  RemoteAgentsStats stats_;
  int64_t episode_ = -1;
  int32_t step_ = 0;
  std::vector<float> memory_;   // (A, H): every agent's latest memory
  std::vector<uint8_t> fresh_;  // (A)
};

// An EpisodePolicyFactory for RunEvaluation with num_threads = 1 that hands out `policy`.
EpisodePolicyFactory SharedPolicyFactory(RemoteAgentsPolicy& policy);

}  // namespace srmt::env

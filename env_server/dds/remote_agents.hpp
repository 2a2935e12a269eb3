// The env server's side of decentralised execution: an EpisodePolicy whose actions come from
// agent processes over DDS. Per step it publishes one step input (the shared-memory snapshot:
// every agent's memory after the previous step, and the observations), then collects each
// agent's answer (memory and action) until a deadline, sending the step input again while
// answers are missing; an agent that did not answer in time stays in place for the step, keeps
// its last memory in the next snapshot and is counted as missed. An agent whose answer writer
// DDS reports gone (EnvServerChannels::GoneAgents: its participant's lease ran out) is not
// waited for until it answers again: a dead agent costs the others one lease, not a deadline
// per step.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <vector>

#include "common/transport/decentralised_channel.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

// What an env server has served, for queries while it serves (srmt_env_client): every
// episode's map, config, seed and actions so far, per environment, and pending resets.
// Thread-safe: the environments' threads write, the query thread reads.
class ServingLog {
 public:
  struct Episode {
    int32_t env_id = 0;
    int64_t episode = 0;  // the environment's episode counter (the agents' `episode`)
    Grid grid;
    EnvConfig config;
    uint64_t seed = 0;
    int num_agents = 0;
    std::vector<int32_t> actions;  // steps x num_agents, so far
    bool restarted = false;        // dropped by a reset (the episode started again)
  };
  void Begin(int32_t env_id, int64_t episode, const Environment& env, uint64_t seed);
  void Step(int32_t env_id, std::span<const int32_t> actions);
  void RequestReset(int32_t env_id);  // throws when env_id has no episode running
  void EndServing();                  // every environment's episodes are over
  bool TakeReset(int32_t env_id);     // true once per request; marks the running episode restarted
  std::vector<Episode> Episodes() const;
  void SetNumEnvs(int n);
  int num_envs() const;

 private:
  mutable std::mutex mutex_;
  std::vector<Episode> episodes_;
  std::map<int32_t, size_t> current_;  // env_id -> its running episode in episodes_
  std::set<int32_t> resets_;
  std::set<int32_t> running_;  // environments serving an episode
  int num_envs_ = 1;
};

struct RemoteAgentsOptions {
  int hidden_size = 16;                      // H of the agents' model (memory vector width)
  std::chrono::milliseconds deadline{2000};  // per step, from observations out
  // The step topics are best effort (docs/decentralised.md): while answers are missing the
  // step input goes out again after `resend`, then after twice as long, ... (0: never). Agents
  // answer a step they have answered from their cached answer.
  std::chrono::milliseconds resend{50};
  int32_t env_id = 0;
  bool record_actions = false;  // keep every step's actions in stats().actions (tests)
  ServingLog* log = nullptr;    // optional: every step logged, resets taken from it
  // Optional: why the agents cannot answer any more (an agent process exited), or "" while
  // they may; WaitForAgents stops waiting as soon as it says so.
  std::function<std::string()> agents_gone;
};

struct RemoteAgentsStats {
  int64_t steps = 0;        // env steps served
  int64_t missed = 0;       // agent-steps without an action in time
  int64_t missed_gone = 0;  // of those, agents DDS reported gone (not waited for)
  int64_t resent = 0;       // step inputs sent again (answers were missing after `resend`)
  int64_t restarts = 0;     // episodes started again by a reset request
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
  bool RestartEpisode() override;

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
  std::vector<float> memory_;               // (A, H): every agent's latest memory
  std::vector<uint8_t> fresh_;              // (A)
  size_t episode_actions_at_ = 0;           // where this episode's actions start in stats_.actions
  transport::StepInputMessage step_input_;  // the step's message, kept for resends
};

// An EpisodePolicyFactory for RunEvaluation with num_threads = 1 that hands out `policy`.
EpisodePolicyFactory SharedPolicyFactory(RemoteAgentsPolicy& policy);

}  // namespace srmt::env

// An evaluation served to agent processes: the instances srmt_eval evaluates a checkpoint on,
// run by RunEvaluation with RemoteAgentsPolicy, so its episodes are those of the centralised
// evaluation whenever the agents answer as the centralised policy would.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "env_server/dds/remote_agents.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/render/episode_record.hpp"

namespace srmt::env {

struct EvalSetOptions {
  std::string set = "bottleneck";  // or a pogema-benchmark config yaml
  std::vector<int> lengths;        // Bottleneck lengths; empty: the paper's test lengths
  int num_seeds = 10;
  int limit = 0;     // benchmark sets: instances per group (0: all)
  int obs_size = 5;  // the model's window: every instance gets obs_radius = obs_size / 2
  // The observation's path channel: shortest paths, or Follower's planner (SRMT-FlwrPlan).
  PathPlanner path_planner = PathPlanner::kShortest;
};

// The instances of srmt_eval --checkpoint (learner/eval/policy_eval.cpp): the SRMT observation,
// the set's instances and seeds, the model's window.
std::vector<EvalInstance> SrmtEvalInstances(const EvalSetOptions& options);

int MaxAgents(const std::vector<EvalInstance>& instances);

struct ServedEvaluation {
  std::vector<EpisodeResult> episodes;  // in the instance order of the centralised evaluation
  std::vector<GroupResult> groups;
  RemoteAgentsStats stats;                   // all environments together (actions: none)
  std::vector<RemoteAgentsStats> env_stats;  // per environment (env_id), actions in its order
  std::vector<int32_t> episode_env;          // the environment each episode was served in
};

// Serves the instances in `num_envs` environments at once (env_id 0..num_envs-1, instance i
// in environment i % num_envs, each environment on its own thread with its own agents): waits
// for MaxAgents(its instances) agents' hello in every environment (throws after
// `wait_agents`), then runs every episode with the agents as the policy (EvalOptions defaults
// as srmt_eval uses). The episodes, seeds and table are those of the centralised evaluation.
ServedEvaluation ServeEvaluation(transport::EnvServerChannels& channels,
                                 const std::vector<EvalInstance>& instances,
                                 const RemoteAgentsOptions& options,
                                 std::chrono::milliseconds wait_agents, int num_envs = 1,
                                 std::function<void(int64_t, int32_t)> on_step = nullptr);

// Replays every served episode from stats.actions (served with record_actions) in a fresh
// environment, checks that it ends with the served metrics (determinism; throws otherwise) and
// writes it as an SVG animation into `dir` (episode-<n>.svg). Returns the files written.
std::vector<std::string> RenderServedEpisodes(const std::vector<EvalInstance>& instances,
                                              const ServedEvaluation& served,
                                              const std::string& dir);

// "missed agent-steps: N of M (agent i: n, ...)" and the step latency's median / p90 / max.
// A replay of served actions in a fresh environment (deterministic for the seed): the frames
// for rendering and the metrics (final when the actions finished the episode).
struct Replayed {
  EpisodeRecord record;
  rollout::EpisodeMetrics metrics;
};
Replayed ReplayEpisode(const Grid& grid, const EnvConfig& config, uint64_t seed,
                       std::span<const int32_t> actions);

// The env server's answer to a client request (srmt_env_client) from its log: "metrics" (JSON:
// every episode so far with its metrics from a replay, and the serving counters), "render"
// (SVG of episode `episode`, -1 the newest, running ones up to their last step) or "reset"
// (environment env_id's running episode starts again from its seed).
transport::ServerReplyMessage AnswerQuery(ServingLog& log,
                                          const transport::ServerRequestMessage& r);

std::string DescribeStats(const RemoteAgentsStats& stats);

}  // namespace srmt::env

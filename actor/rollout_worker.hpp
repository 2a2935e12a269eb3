// A rollout worker: E environments, every agent's memory and history, one batched SRMT
// inference per step for all agents of all envs, sampled actions, and trajectory chunks of
// `rollout` steps per env delivered to a ChunkSink; weights from a WeightsSource.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "actor/agent_memory.hpp"
#include "actor/env_group.hpp"
#include "actor/episodes.hpp"
#include "actor/rollout/seam.hpp"
#include "actor/rollout/trajectory.hpp"
#include "common/srmt/model.hpp"
#include "env_server/env/metrics.hpp"
#include "env_server/map/rng.hpp"

namespace srmt::actor {

struct RolloutWorkerConfig {
  int worker_id = 0;
  int num_envs = 4;
  int rollout = 8;            // T: steps per chunk
  uint64_t seed = 0;          // envs from DeriveSeed(seed, 0), actions from DeriveSeed(seed, 1)
  double reward_scale = 1.0;  // r := clamp(r * reward_scale, -reward_clip, reward_clip)
  double reward_clip = 1000.0;
  // Synchronous sampling (Sample Factory async_rl false): after this many rollouts on one
  // weights version the worker waits for newer weights. 0: never waits (async).
  int64_t rollouts_per_version = 0;
};

// Where a worker's time went (seconds) and how much it did.
struct RolloutTimings {
  double env = 0.0;        // EnvGroup::Step (incl. episode starts)
  double inference = 0.0;  // SrmtModel::Infer
  double assembly = 0.0;   // batch, sampling, chunk filling, memory update
  double waiting = 0.0;    // for weights (synchronous mode)
  double pushing = 0.0;    // in ChunkSink::Push (back-pressure)
  int64_t env_steps = 0;   // environment steps (one per env per step)
  int64_t agent_steps = 0;
  int64_t chunks = 0;
};

class RolloutWorker {
 public:
  // `sink` and `weights` must outlive the worker.
  RolloutWorker(const RolloutWorkerConfig& config, const model::ModelConfig& model,
                std::shared_ptr<const EpisodeSource> episodes, rollout::ChunkSink* sink,
                rollout::WeightsSource* weights);

  // Collects one rollout (T steps of every env) and pushes its E chunks, env order. Picks up
  // the newest weights first (waiting for the first ones, or in synchronous mode for newer
  // ones once rollouts_per_version is used up). Returns false when stopped or the sink closed.
  bool CollectRollout(const std::atomic<bool>& stop);
  // CollectRollout until it returns false.
  void Run(const std::atomic<bool>& stop);

  int64_t weights_version() const { return version_; }
  const RolloutWorkerConfig& config() const { return config_; }
  const EnvGroup& envs() const { return envs_; }
  const AgentMemory& agent_memory() const { return memory_; }
  rollout::ChunkShape chunk_shape() const;
  // Thread-safe snapshot of the timings.
  RolloutTimings timings() const;
  // Metrics of the episodes finished since the last call (thread-safe).
  std::vector<env::EpisodeMetrics> DrainEpisodes();

 private:
  bool UpdateWeights(const std::atomic<bool>& stop);
  void RecordInputs(int t);  // the model inputs of step t into every env's chunk

  RolloutWorkerConfig config_;
  model::SrmtModel<float> model_;
  EnvGroup envs_;
  AgentMemory memory_;
  rollout::ChunkSink* sink_;
  rollout::WeightsSource* weights_;
  env::Rng action_rng_;
  int64_t version_ = -1;
  int64_t rollouts_on_version_ = 0;
  int64_t sequence_ = 0;
  std::vector<rollout::TrajectoryChunk> chunks_;  // (E) the chunks being filled

  // Step buffers, row r = env * A + agent.
  std::vector<float> logits_;      // (E*A, N)
  std::vector<float> values_;      // (E*A)
  std::vector<float> new_memory_;  // (E*A, H)
  std::vector<float> encoding_;    // (E*A, H)
  std::vector<int32_t> actions_;   // (E*A)

  mutable std::mutex stats_mu_;
  RolloutTimings timings_;
  std::vector<env::EpisodeMetrics> finished_;
};

}  // namespace srmt::actor

// A rollout worker: E environments, every agent's memory and history, one batched SRMT
// inference per step for all agents of all envs, sampled actions, and trajectory chunks of
// `rollout` steps per env delivered to a ChunkSink; weights from a WeightsSource.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "common/checkpoint/byte_io.hpp"
#include "common/config/config.hpp"
#include "common/model/agent_memory.hpp"
#include "common/model/model.hpp"
#include "common/rollout/local_actors.hpp"
#include "common/rollout/seam.hpp"
#include "common/rollout/trajectory.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/env_pool.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/env/metrics.hpp"

namespace srmt::actor {

struct RolloutWorkerConfig {
  int worker_id = 0;
  int num_envs = 4;
  int rollout = 8;    // T: steps per chunk
  uint64_t seed = 0;  // envs from util::DeriveSeed(seed, 0), actions from util::DeriveSeed(seed, 1)
  double reward_scale = 1.0;  // r := clamp(r * reward_scale, -reward_clip, reward_clip)
  double reward_clip = 1000.0;
  // Synchronous sampling (Sample Factory async_rl false): after this many rollouts on one
  // weights version the worker waits for newer weights. 0: never waits (async).
  int64_t rollouts_per_version = 0;
  // Threads of this worker's inference (sampling.inference_threads); 0: the process's count.
  int inference_threads = 0;
};

// A worker's config from an experiment config, shared by srmt_train's threads and srmt_actor
// processes (a fleet repeats an in-process run only if both use the same rules): rollout,
// reward scale and clip, and synchronous sampling (sampling.async_rl false) as
// rollouts_per_version = ceil(experience / (num_actors * num_envs * agents * rollout)), so that
// together the actors collect one experience batch per weights version. worker_id and seed are
// left to the caller.
RolloutWorkerConfig RolloutWorkerConfigFrom(const config::Config& config, int num_envs,
                                            int num_actors);

class RolloutWorker {
 public:
  // `sink` and `weights` must outlive the worker.
  RolloutWorker(const RolloutWorkerConfig& config, const model::ModelConfig& model,
                std::shared_ptr<const env::EpisodeSource> episodes, rollout::ChunkSink* sink,
                rollout::WeightsSource* weights);

  // Collects one rollout (T steps of every env) and pushes its E chunks, env order. Picks up
  // the newest weights first (waiting for the first ones, or in synchronous mode for newer
  // ones once rollouts_per_version is used up). Returns false when stopped or the sink closed.
  bool CollectRollout(const std::atomic<bool>& stop);
  // CollectRollout until it returns false.
  void Run(const std::atomic<bool>& stop);

  int64_t weights_version() const { return version_; }
  const RolloutWorkerConfig& config() const { return config_; }
  const env::EnvPool& envs() const { return envs_; }
  const model::AgentMemory& agent_memory() const { return memory_; }
  rollout::ChunkShape chunk_shape() const;
  // Thread-safe snapshot of the timings.
  rollout::RolloutTimings timings() const;
  // Metrics of the episodes finished since the last call (thread-safe).
  std::vector<rollout::EpisodeMetrics> DrainEpisodes();

  // Checkpoints. SaveState waits until the worker is between rollouts (CollectRollout holds
  // a lock from after its weights update until its chunks are pushed and its episodes
  // recorded), so the state is a rollout boundary: in synchronous mode, once a worker has
  // used up its rollouts on a version it waits for newer weights and the state is exactly
  // where it stopped. It holds the action generator, weights version, rollout and sequence
  // counters, timings, the environments (EnvPool::SaveState), every agent's memory and, only
  // when the next rollout would run on the current weights, those weights. Episodes not yet
  // drained are not part of it: drain after SaveState. Thread-safe against CollectRollout;
  // do not call it from the worker's own thread.
  void SaveState(checkpoint::ByteWriter& out) const;
  // Before the worker runs: restores a SaveState of a worker of the same id and sizes; a
  // state saved without weights makes the next rollout wait for weights newer than the
  // saved version. Throws CheckpointError on a mismatch or a state that does not replay.
  void LoadState(checkpoint::ByteReader& in);

 private:
  // Takes the newest weights (waiting when MustWaitForWeights), then locks rollout_lock.
  bool UpdateWeights(const std::atomic<bool>& stop, std::unique_lock<std::mutex>& rollout_lock);
  bool MustWaitForWeights() const;
  void RecordInputs(int t);  // the model inputs of step t into every env's chunk

  RolloutWorkerConfig config_;
  model::SrmtModel<float> model_;
  env::EnvPool envs_;
  model::AgentMemory memory_;
  rollout::ChunkSink* sink_;
  rollout::WeightsSource* weights_;
  util::Rng action_rng_;
  int64_t version_ = -1;
  int64_t rollouts_on_version_ = 0;
  int64_t sequence_ = 0;
  bool weights_stale_ = false;  // restored without weights: wait for newer ones
  // Held by CollectRollout from after its weights update until its chunks are pushed.
  mutable std::mutex rollout_mu_;
  std::vector<rollout::TrajectoryChunk> chunks_;  // (E) the chunks being filled

  // Step buffers, row r = env * A + agent.
  std::vector<float> logits_;      // (E*A, N)
  std::vector<float> values_;      // (E*A)
  std::vector<float> new_memory_;  // (E*A, H)
  std::vector<float> encoding_;    // (E*A, H)
  std::vector<int32_t> actions_;   // (E*A)

  mutable std::mutex stats_mu_;
  rollout::RolloutTimings timings_;
  std::vector<rollout::EpisodeMetrics> finished_;
};

}  // namespace srmt::actor

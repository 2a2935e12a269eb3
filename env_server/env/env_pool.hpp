// E environments stepped into contiguous buffers the pool owns, so an actor reads all
// observations (E,A,3,m,m) in place; stepped by T worker threads (or the calling thread),
// deterministic and independent of T. The one env pool: training's rollout workers use it with
// an EpisodeSource (a new map and starts every episode, as the reference trains), the
// throughput evaluation with fixed maps.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "common/checkpoint/byte_io.hpp"
#include "common/rollout/episode_metrics.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/map/distance.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct PoolConfig {
  int num_envs = 1;
  int num_threads = 1;  // <= 1: stepped in the calling thread
  uint64_t seed = 0;    // env i draws its episode seeds from util::Rng(util::DeriveSeed(seed, i))
  // On the step an episode ends, keep that step's rewards, terminated and truncated flags, record
  // its metrics and reset the env at once (Sample Factory's auto-reset): observations and active
  // flags then describe the new episode's first state.
  bool auto_reset = false;
};

class EnvPool {
 public:
  // Fixed maps: `grids` is one map for all envs, or one per env; each env keeps its map for
  // its lifetime and a Reset draws new starts and goals from its next episode seed. Call Reset
  // before the first Step. Throws std::invalid_argument on a bad config.
  EnvPool(PoolConfig pool, std::vector<Grid> grids, EnvConfig env, DistanceCache* cache = nullptr);
  // Every episode from `source` (its map, starts and config made from the episode seed), the
  // environment rebuilt at each episode start; the first episodes start here. Every episode
  // must have the same agent count and observation window. Actions are logged per episode, so
  // that SaveState / LoadState can rebuild the environments. `cache` (nullptr: the
  // process-wide one) must outlive the pool.
  EnvPool(PoolConfig pool, std::shared_ptr<const EpisodeSource> source,
          DistanceCache* cache = nullptr);
  ~EnvPool();  // sets the stop flag and joins every worker
  EnvPool(const EnvPool&) = delete;
  EnvPool& operator=(const EnvPool&) = delete;

  void Reset();                                 // every env, a new episode
  void Step(std::span<const int32_t> actions);  // (E,A); without auto_reset, done envs are skipped

  int num_envs() const { return int(envs_.size()); }
  int num_agents() const { return num_agents_; }
  int window() const { return window_; }
  Environment& env(int i) { return *envs_[size_t(i)]; }
  const Environment& env(int i) const { return *envs_[size_t(i)]; }

  std::span<const float> observations() const { return observations_; }  // (E,A,3,m,m)
  std::span<const float> rewards() const { return rewards_; }            // (E,A)
  std::span<const uint8_t> terminated() const { return terminated_; }    // (E,A)
  std::span<const uint8_t> truncated() const { return truncated_; }      // (E,A)
  std::span<const uint8_t> active() const { return active_; }            // (E,A)
  // (E) 1 when the env's episode ended on the last Step (and, with auto_reset, was restarted).
  std::span<const uint8_t> episode_done() const { return episode_done_; }
  // Metrics of each env's last finished episode (final == false until one has finished).
  std::span<const rollout::EpisodeMetrics> last_metrics() const { return last_metrics_; }
  // Episodes finished so far per env.
  std::span<const int64_t> episodes() const { return episodes_; }
  // The seed env i's current episode was made from, and (episode source only) the actions
  // taken in it so far ((steps, A), step-major).
  uint64_t episode_seed(int i) const { return episode_seeds_[size_t(i)]; }
  std::span<const int32_t> action_log(int i) const { return action_logs_[size_t(i)]; }

  // Checkpoints of a pool over an episode source, without the environments' internals: the
  // seed generators, each episode's seed and action log, the episode counters, last metrics,
  // done flags and the output buffers. LoadState rebuilds each env's episode from its seed and
  // replays its actions (environments are deterministic), then checks that the replay
  // reproduces the saved observations and active flags; it throws CheckpointError when the
  // sizes differ or the state does not replay (another map source or environment version),
  // leaving this pool unchanged.
  void SaveState(checkpoint::ByteWriter& out) const;
  void LoadState(checkpoint::ByteReader& in);

 private:
  void Allocate();
  StepOutput OutputOf(int i);
  void StartEpisode(int i, bool write_step_fields);
  void StepEnv(int i);
  void RunBatch(bool reset);
  void WorkerLoop();
  void ProcessEnvs(bool reset);

  PoolConfig config_;
  std::shared_ptr<const EpisodeSource> source_;  // nullptr: fixed maps
  DistanceCache* cache_ = nullptr;
  int num_agents_ = 0;
  int window_ = 0;
  size_t obs_per_env_ = 0;
  std::vector<std::unique_ptr<Environment>> envs_;        // (E)
  std::vector<util::Rng> seed_rngs_;                      // (E)
  std::vector<float> observations_;                       // (E,A,3,m,m)
  std::vector<float> rewards_;                            // (E,A)
  std::vector<uint8_t> terminated_, truncated_, active_;  // (E,A)
  std::vector<uint8_t> episode_done_;                     // (E)
  std::vector<rollout::EpisodeMetrics> last_metrics_;     // (E)
  std::vector<int64_t> episodes_;                         // (E)
  std::vector<uint64_t> episode_seeds_;                   // (E)
  std::vector<std::vector<int32_t>> action_logs_;         // (E)(steps*A), episode source only

  // Batch hand-off: the caller publishes a generation; workers claim envs from next_env_ and the
  // last one to finish wakes the caller.
  std::span<const int32_t> actions_;
  bool batch_is_reset_ = false;
  std::mutex mu_;
  std::condition_variable work_cv_, done_cv_;
  uint64_t generation_ = 0;
  int workers_busy_ = 0;
  std::atomic<int> next_env_{0};
  bool stop_ = false;
  std::vector<std::thread> workers_;
  std::exception_ptr error_;
};

}  // namespace srmt::env

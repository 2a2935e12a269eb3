// E environments stepped by T worker threads into contiguous buffers the pool owns, so an actor
// reads all observations (E,A,3,m,m) in place. Deterministic and independent of T.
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

#include "env_server/env/env_config.hpp"
#include "env_server/env/environment.hpp"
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
  // `grids`: one map for all envs, or one per env. Throws std::invalid_argument on a bad config.
  EnvPool(PoolConfig pool, std::vector<Grid> grids, EnvConfig env, DistanceCache* cache = nullptr);
  ~EnvPool();  // sets the stop flag and joins every worker
  EnvPool(const EnvPool&) = delete;
  EnvPool& operator=(const EnvPool&) = delete;

  void Reset();                                 // every env, new episode seeds
  void Step(std::span<const int32_t> actions);  // (E,A); without auto_reset, done envs are skipped

  int num_envs() const { return int(envs_.size()); }
  int num_agents() const { return num_agents_; }
  int window() const { return window_; }
  Environment& env(int i) { return *envs_[i]; }
  const Environment& env(int i) const { return *envs_[i]; }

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

 private:
  StepOutput OutputOf(int i);
  void ResetEnv(int i, bool write_step_fields);
  void StepEnv(int i);
  void RunBatch(bool reset);
  void WorkerLoop();
  void ProcessEnvs(bool reset);

  PoolConfig config_;
  int num_agents_ = 0;
  int window_ = 0;
  size_t obs_per_env_ = 0;
  std::vector<std::unique_ptr<Environment>> envs_;
  std::vector<util::Rng> seed_rngs_;  // (E)
  std::vector<float> observations_;
  std::vector<float> rewards_;
  std::vector<uint8_t> terminated_, truncated_, active_, episode_done_;
  std::vector<rollout::EpisodeMetrics> last_metrics_;
  std::vector<int64_t> episodes_;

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

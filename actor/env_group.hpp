// E environments of one rollout worker, each starting a new episode (new map and starts from
// an EpisodeSource) the step its episode ends, writing into contiguous buffers it owns.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/checkpoint/byte_io.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/env/metrics.hpp"
#include "env_server/map/distance.hpp"

namespace srmt::actor {

// env_server's EnvPool keeps each env's map and starts for its lifetime; the reference draws
// both per episode, so this group rebuilds an env's Environment at every episode start. All
// envs are stepped in the calling thread (each rollout worker is a thread of its own).
class EnvGroup {
 public:
  // Env i draws its episode seeds from Rng(DeriveSeed(seed, i)). Every episode must have the
  // same agent count and observation window. `cache` (nullptr: the process-wide one) must
  // outlive the group.
  EnvGroup(int num_envs, std::shared_ptr<const env::EpisodeSource> source, uint64_t seed,
           env::DistanceCache* cache = nullptr);

  void Reset();  // every env: a new episode
  // Actions (E,A). Sample Factory's auto-reset: an env whose episode ends keeps this step's
  // rewards and flags, records its metrics and starts a new episode, writing its first
  // observation.
  void Step(std::span<const int32_t> actions);

  int num_envs() const { return int(envs_.size()); }
  int num_agents() const { return num_agents_; }
  int window() const { return window_; }
  const env::Environment& env(int i) const { return *envs_[size_t(i)]; }

  std::span<const float> observations() const { return observations_; }    // (E,A,3,m,m)
  std::span<const float> rewards() const { return rewards_; }              // (E,A)
  std::span<const uint8_t> terminated() const { return terminated_; }      // (E,A)
  std::span<const uint8_t> truncated() const { return truncated_; }        // (E,A)
  std::span<const uint8_t> active() const { return active_; }              // (E,A)
  std::span<const uint8_t> episode_done() const { return episode_done_; }  // (E)
  std::span<const rollout::EpisodeMetrics> last_metrics() const { return last_metrics_; }  // (E)
  std::span<const int64_t> episodes() const { return episodes_; }                      // (E)
  // The seed env i's current episode was made from, and the actions taken in it so far
  // ((steps, A), step-major).
  uint64_t episode_seed(int i) const { return episode_seeds_[size_t(i)]; }
  std::span<const int32_t> action_log(int i) const { return action_logs_[size_t(i)]; }

  // Checkpoints without the environments' internals: the seed generators, each episode's
  // seed and action log, the episode counters, last metrics, done flags and the output
  // buffers. LoadState rebuilds each env's episode from its seed and replays its actions
  // (environments are deterministic), then checks that the replay reproduces the saved
  // observations and active flags; it throws CheckpointError when the sizes differ or the
  // state does not replay (another map source or environment version), leaving this group
  // unchanged.
  void SaveState(checkpoint::ByteWriter& out) const;
  void LoadState(checkpoint::ByteReader& in);

 private:
  env::StepOutput OutputOf(int i);
  void StartEpisode(int i, bool write_step_fields);

  std::shared_ptr<const env::EpisodeSource> source_;
  env::DistanceCache* cache_;
  int num_agents_ = 0;
  int window_ = 0;
  size_t obs_per_env_ = 0;
  std::vector<std::unique_ptr<env::Environment>> envs_;   // (E)
  std::vector<util::Rng> seed_rngs_;                      // (E)
  std::vector<float> observations_;                       // (E,A,3,m,m)
  std::vector<float> rewards_;                            // (E,A)
  std::vector<uint8_t> terminated_, truncated_, active_;  // (E,A)
  std::vector<uint8_t> episode_done_;                     // (E)
  std::vector<rollout::EpisodeMetrics> last_metrics_;     // (E)
  std::vector<int64_t> episodes_;                         // (E)
  std::vector<uint64_t> episode_seeds_;                   // (E)
  std::vector<std::vector<int32_t>> action_logs_;         // (E)(steps*A)
};

}  // namespace srmt::actor

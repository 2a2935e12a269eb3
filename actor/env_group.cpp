// A rollout worker's environments: per-episode rebuild, auto-reset, contiguous buffers.
#include "actor/env_group.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "common/util/check.hpp"

namespace srmt::actor {

EnvGroup::EnvGroup(int num_envs, std::shared_ptr<const EpisodeSource> source, uint64_t seed,
                   env::DistanceCache* cache)
    : source_(std::move(source)), cache_(cache) {
  if (num_envs < 1)
    throw std::invalid_argument(fmt::format("EnvGroup: num_envs must be >= 1, got {}", num_envs));
  if (!source_) throw std::invalid_argument("EnvGroup: no episode source");
  for (int i = 0; i < num_envs; ++i) seed_rngs_.emplace_back(env::DeriveSeed(seed, uint64_t(i)));
  // The first episodes fix the sizes (later episodes are checked against them).
  for (int i = 0; i < num_envs; ++i) {
    Episode ep = source_->Make(seed_rngs_[size_t(i)].Next());
    envs_.push_back(std::make_unique<env::Environment>(std::move(ep.grid), ep.config, cache_));
  }
  num_agents_ = envs_[0]->num_agents();
  window_ = envs_[0]->window();
  obs_per_env_ = size_t(num_agents_) * envs_[0]->obs_floats_per_agent();
  const size_t e = size_t(num_envs), ea = e * size_t(num_agents_);
  observations_.assign(e * obs_per_env_, 0.0f);
  rewards_.assign(ea, 0.0f);
  terminated_.assign(ea, 0);
  truncated_.assign(ea, 0);
  active_.assign(ea, 0);
  episode_done_.assign(e, 0);
  last_metrics_.assign(e, env::EpisodeMetrics{});
  episodes_.assign(e, 0);
  for (int i = 0; i < num_envs; ++i) envs_[size_t(i)]->Reset(OutputOf(i));
}

env::StepOutput EnvGroup::OutputOf(int i) {
  const size_t a = size_t(num_agents_), k = size_t(i);
  return env::StepOutput{
      std::span<float>(observations_).subspan(k * obs_per_env_, obs_per_env_),
      std::span<float>(rewards_).subspan(k * a, a),
      std::span<uint8_t>(terminated_).subspan(k * a, a),
      std::span<uint8_t>(truncated_).subspan(k * a, a),
      std::span<uint8_t>(active_).subspan(k * a, a),
  };
}

void EnvGroup::StartEpisode(int i, bool write_step_fields) {
  Episode ep = source_->Make(seed_rngs_[size_t(i)].Next());
  auto fresh = std::make_unique<env::Environment>(std::move(ep.grid), ep.config, cache_);
  SRMT_CHECK_EQ(fresh->num_agents(), num_agents_);
  SRMT_CHECK_EQ(fresh->window(), window_);
  envs_[size_t(i)] = std::move(fresh);
  env::StepOutput out = OutputOf(i);
  if (!write_step_fields) out.rewards = {}, out.terminated = {}, out.truncated = {};
  envs_[size_t(i)]->Reset(out);
}

void EnvGroup::Reset() {
  for (int i = 0; i < num_envs(); ++i) {
    StartEpisode(i, /*write_step_fields=*/true);
    episode_done_[size_t(i)] = 0;
  }
}

void EnvGroup::Step(std::span<const int32_t> actions) {
  const size_t a = size_t(num_agents_);
  SRMT_CHECK_EQ(actions.size(), size_t(num_envs()) * a);
  for (int i = 0; i < num_envs(); ++i) {
    env::Environment& e = *envs_[size_t(i)];
    e.Step(actions.subspan(size_t(i) * a, a), OutputOf(i));
    episode_done_[size_t(i)] = e.done() ? 1 : 0;
    if (e.done()) {
      last_metrics_[size_t(i)] = e.metrics();
      ++episodes_[size_t(i)];
      StartEpisode(i, /*write_step_fields=*/false);
    }
  }
}

}  // namespace srmt::actor

// The pool's batch step: a generation counter hands each batch to the workers, which claim envs
// one at a time; results land in the pool's contiguous buffers.
#include "env_server/env/env_pool.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "common/util/check.hpp"

namespace srmt::env {

EnvPool::EnvPool(PoolConfig pool, std::vector<Grid> grids, EnvConfig env, DistanceCache* cache)
    : config_(pool) {
  if (config_.num_envs < 1) {
    throw std::invalid_argument(fmt::format("num_envs must be >= 1, got {}", config_.num_envs));
  }
  if (grids.size() != 1 && grids.size() != size_t(config_.num_envs)) {
    throw std::invalid_argument(fmt::format("EnvPool needs 1 or num_envs = {} grids, got {}",
                                            config_.num_envs, grids.size()));
  }
  const size_t e = size_t(config_.num_envs);
  envs_.reserve(e);
  for (size_t i = 0; i < e; ++i) {
    const Grid& g = grids.size() == 1 ? grids[0] : grids[i];
    envs_.push_back(std::make_unique<Environment>(g, env, cache));
  }
  num_agents_ = envs_[0]->num_agents();
  window_ = envs_[0]->window();
  obs_per_env_ = size_t(num_agents_) * envs_[0]->obs_floats_per_agent();
  for (size_t i = 0; i < e; ++i) seed_rngs_.emplace_back(util::DeriveSeed(config_.seed, i));
  const size_t ea = e * size_t(num_agents_);
  observations_.assign(e * obs_per_env_, 0.0f);
  rewards_.assign(ea, 0.0f);
  terminated_.assign(ea, 0);
  truncated_.assign(ea, 0);
  active_.assign(ea, 0);
  episode_done_.assign(e, 0);
  last_metrics_.assign(e, rollout::EpisodeMetrics{});
  episodes_.assign(e, 0);
  if (config_.num_threads > 1) {
    for (int t = 0; t < config_.num_threads; ++t) workers_.emplace_back([this] { WorkerLoop(); });
  }
}

EnvPool::~EnvPool() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  work_cv_.notify_all();
  for (auto& w : workers_) w.join();
}

StepOutput EnvPool::OutputOf(int i) {
  const size_t a = size_t(num_agents_), k = size_t(i);
  return StepOutput{
      std::span<float>(observations_).subspan(k * obs_per_env_, obs_per_env_),
      std::span<float>(rewards_).subspan(k * a, a),
      std::span<uint8_t>(terminated_).subspan(k * a, a),
      std::span<uint8_t>(truncated_).subspan(k * a, a),
      std::span<uint8_t>(active_).subspan(k * a, a),
  };
}

void EnvPool::ResetEnv(int i, bool write_step_fields) {
  StepOutput out = OutputOf(i);
  if (!write_step_fields) out.rewards = {}, out.terminated = {}, out.truncated = {};
  envs_[size_t(i)]->Reset(seed_rngs_[size_t(i)].Next(), out);
}

void EnvPool::StepEnv(int i) {
  Environment& env = *envs_[size_t(i)];
  episode_done_[size_t(i)] = 0;
  if (env.done()) return;  // without auto_reset a finished env waits for Reset
  const size_t a = size_t(num_agents_);
  env.Step(actions_.subspan(size_t(i) * a, a), OutputOf(i));
  if (env.done()) {
    episode_done_[size_t(i)] = 1;
    last_metrics_[size_t(i)] = env.metrics();
    ++episodes_[size_t(i)];
    if (config_.auto_reset) ResetEnv(i, /*write_step_fields=*/false);
  }
}

void EnvPool::ProcessEnvs(bool reset) {
  const int e = num_envs();
  for (int i = next_env_.fetch_add(1); i < e; i = next_env_.fetch_add(1)) {
    if (reset) {
      ResetEnv(i, /*write_step_fields=*/true);
      episode_done_[size_t(i)] = 0;
    } else {
      StepEnv(i);
    }
  }
}

void EnvPool::WorkerLoop() {
  uint64_t seen = 0;
  while (true) {
    bool reset;
    {
      std::unique_lock lock(mu_);
      work_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      reset = batch_is_reset_;
    }
    try {
      ProcessEnvs(reset);
    } catch (...) {
      std::lock_guard lock(mu_);
      if (!error_) error_ = std::current_exception();
      next_env_.store(num_envs());  // the others stop claiming work
    }
    std::lock_guard lock(mu_);
    if (--workers_busy_ == 0) done_cv_.notify_one();
  }
}

void EnvPool::RunBatch(bool reset) {
  next_env_.store(0);
  if (workers_.empty()) {
    ProcessEnvs(reset);
    return;
  }
  {
    std::lock_guard lock(mu_);
    batch_is_reset_ = reset;
    workers_busy_ = int(workers_.size());
    error_ = nullptr;
    ++generation_;
  }
  work_cv_.notify_all();
  std::unique_lock lock(mu_);
  done_cv_.wait(lock, [&] { return workers_busy_ == 0; });
  if (error_) std::rethrow_exception(error_);
}

void EnvPool::Reset() { RunBatch(/*reset=*/true); }

void EnvPool::Step(std::span<const int32_t> actions) {
  if (actions.size() != size_t(num_envs()) * size_t(num_agents_)) {
    throw std::invalid_argument(fmt::format("EnvPool::Step expected {}x{} actions, got {}",
                                            num_envs(), num_agents_, actions.size()));
  }
  actions_ = actions;
  RunBatch(/*reset=*/false);
}

}  // namespace srmt::env

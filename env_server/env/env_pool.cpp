// The pool: per-episode rebuild from an episode source or fixed maps, auto-reset, contiguous
// buffers; a generation counter hands each batch to the workers, which claim envs one at a time.
#include "env_server/env/env_pool.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "common/checkpoint/checkpoint_error.hpp"
#include "common/util/check.hpp"

namespace srmt::env {

EnvPool::EnvPool(PoolConfig pool, std::vector<Grid> grids, EnvConfig env, DistanceCache* cache)
    : config_(pool), cache_(cache) {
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
  for (size_t i = 0; i < e; ++i) seed_rngs_.emplace_back(util::DeriveSeed(config_.seed, i));
  Allocate();
}

EnvPool::EnvPool(PoolConfig pool, std::shared_ptr<const EpisodeSource> source, DistanceCache* cache)
    : config_(pool), source_(std::move(source)), cache_(cache) {
  if (config_.num_envs < 1) {
    throw std::invalid_argument(fmt::format("num_envs must be >= 1, got {}", config_.num_envs));
  }
  if (!source_) throw std::invalid_argument("EnvPool: no episode source");
  const size_t e = size_t(config_.num_envs);
  for (size_t i = 0; i < e; ++i) seed_rngs_.emplace_back(util::DeriveSeed(config_.seed, i));
  // The first episodes fix the sizes (later episodes are checked against them).
  for (size_t i = 0; i < e; ++i) {
    episode_seeds_.push_back(seed_rngs_[i].Next());
    Episode ep = source_->Make(episode_seeds_.back());
    envs_.push_back(std::make_unique<Environment>(std::move(ep.grid), ep.config, cache_));
  }
  Allocate();
  for (int i = 0; i < num_envs(); ++i) envs_[size_t(i)]->Reset(OutputOf(i));
}

void EnvPool::Allocate() {
  num_agents_ = envs_[0]->num_agents();
  window_ = envs_[0]->window();
  obs_per_env_ = size_t(num_agents_) * envs_[0]->obs_floats_per_agent();
  const size_t e = envs_.size(), ea = e * size_t(num_agents_);
  observations_.assign(e * obs_per_env_, 0.0f);
  rewards_.assign(ea, 0.0f);
  terminated_.assign(ea, 0);
  truncated_.assign(ea, 0);
  active_.assign(ea, 0);
  episode_done_.assign(e, 0);
  last_metrics_.assign(e, rollout::EpisodeMetrics{});
  episodes_.assign(e, 0);
  episode_seeds_.resize(e, 0);
  action_logs_.assign(e, {});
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

void EnvPool::StartEpisode(int i, bool write_step_fields) {
  StepOutput out = OutputOf(i);
  if (!write_step_fields) out.rewards = {}, out.terminated = {}, out.truncated = {};
  const uint64_t seed = episode_seeds_[size_t(i)] = seed_rngs_[size_t(i)].Next();
  if (!source_) {
    envs_[size_t(i)]->Reset(seed, out);
    return;
  }
  action_logs_[size_t(i)].clear();
  Episode ep = source_->Make(seed);
  auto fresh = std::make_unique<Environment>(std::move(ep.grid), ep.config, cache_);
  SRMT_CHECK_EQ(fresh->num_agents(), num_agents_);
  SRMT_CHECK_EQ(fresh->window(), window_);
  envs_[size_t(i)] = std::move(fresh);
  envs_[size_t(i)]->Reset(out);
}

void EnvPool::StepEnv(int i) {
  Environment& env = *envs_[size_t(i)];
  episode_done_[size_t(i)] = 0;
  if (env.done()) return;  // without auto_reset a finished env waits for Reset
  const size_t a = size_t(num_agents_);
  const auto act = actions_.subspan(size_t(i) * a, a);
  if (source_)
    action_logs_[size_t(i)].insert(action_logs_[size_t(i)].end(), act.begin(), act.end());
  env.Step(act, OutputOf(i));
  if (env.done()) {
    episode_done_[size_t(i)] = 1;
    last_metrics_[size_t(i)] = env.metrics();
    ++episodes_[size_t(i)];
    if (config_.auto_reset) StartEpisode(i, /*write_step_fields=*/false);
  }
}

void EnvPool::ProcessEnvs(bool reset) {
  const int e = num_envs();
  for (int i = next_env_.fetch_add(1); i < e; i = next_env_.fetch_add(1)) {
    if (reset) {
      StartEpisode(i, /*write_step_fields=*/true);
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

namespace {

void PutMetrics(checkpoint::ByteWriter& out, const rollout::EpisodeMetrics& m) {
  out.Put(m.isr);
  out.Put(m.csr);
  out.Put(m.soc);
  out.Put<int32_t>(m.makespan);
  out.Put(m.ep_length);
  out.Put(m.goals_reached);
  out.Put(m.avg_throughput);
  out.Put<int32_t>(m.steps);
  out.Put<uint8_t>(m.final ? 1 : 0);
}

rollout::EpisodeMetrics GetMetrics(checkpoint::ByteReader& in) {
  rollout::EpisodeMetrics m;
  m.isr = in.Get<double>();
  m.csr = in.Get<double>();
  m.soc = in.Get<int64_t>();
  m.makespan = in.Get<int32_t>();
  m.ep_length = in.Get<double>();
  m.goals_reached = in.Get<int64_t>();
  m.avg_throughput = in.Get<double>();
  m.steps = in.Get<int32_t>();
  m.final = in.Get<uint8_t>() != 0;
  return m;
}

}  // namespace

void EnvPool::SaveState(checkpoint::ByteWriter& out) const {
  SRMT_CHECK(source_ != nullptr, "EnvPool::SaveState needs a pool over an episode source");
  out.PutTag("ENVG");
  out.Put<int32_t>(num_envs());
  out.Put<int32_t>(num_agents_);
  out.Put<uint64_t>(obs_per_env_);
  for (int i = 0; i < num_envs(); ++i) {
    for (uint64_t w : seed_rngs_[size_t(i)].state()) out.Put(w);
    out.Put(episode_seeds_[size_t(i)]);
    out.Put(episodes_[size_t(i)]);
    out.Put(episode_done_[size_t(i)]);
    PutMetrics(out, last_metrics_[size_t(i)]);
    out.PutVector(action_logs_[size_t(i)]);
  }
  out.PutVector(observations_);
  out.PutVector(rewards_);
  out.PutVector(terminated_);
  out.PutVector(truncated_);
  out.PutVector(active_);
}

void EnvPool::LoadState(checkpoint::ByteReader& in) {
  SRMT_CHECK(source_ != nullptr, "EnvPool::LoadState needs a pool over an episode source");
  in.ExpectTag("ENVG");
  const int32_t e = in.Get<int32_t>(), a = in.Get<int32_t>();
  const uint64_t obs = in.Get<uint64_t>();
  if (e != num_envs() || a != num_agents_ || obs != obs_per_env_) {
    throw checkpoint::CheckpointError(fmt::format(
        "{}: environments of {} envs x {} agents ({} observation floats per env); this pool "
        "has {} x {} ({})",
        in.what(), e, a, obs, num_envs(), num_agents_, obs_per_env_));
  }
  const size_t n = size_t(e), na = size_t(a);
  std::vector<util::Rng> seed_rngs(n);
  std::vector<uint64_t> episode_seeds(n);
  std::vector<int64_t> episodes(n);
  std::vector<uint8_t> episode_done(n);
  std::vector<rollout::EpisodeMetrics> last_metrics(n);
  std::vector<std::vector<int32_t>> action_logs(n);
  for (size_t i = 0; i < n; ++i) {
    std::array<uint64_t, 4> st;
    for (uint64_t& w : st) w = in.Get<uint64_t>();
    try {
      seed_rngs[i].set_state(st);
    } catch (const std::invalid_argument& err) {
      throw checkpoint::CheckpointError(in.what() + ": env " + std::to_string(i) + ": " +
                                        err.what());
    }
    episode_seeds[i] = in.Get<uint64_t>();
    episodes[i] = in.Get<int64_t>();
    episode_done[i] = in.Get<uint8_t>();
    last_metrics[i] = GetMetrics(in);
    action_logs[i] = in.GetVector<int32_t>();
    if (action_logs[i].size() % na != 0) {
      throw checkpoint::CheckpointError(
          fmt::format("{}: env {}: action log of {} actions is not whole steps of {} agents",
                      in.what(), i, action_logs[i].size(), na));
    }
  }
  std::vector<float> observations = in.GetVector<float>(observations_.size(), "observations");
  std::vector<float> rewards = in.GetVector<float>(rewards_.size(), "rewards");
  std::vector<uint8_t> terminated = in.GetVector<uint8_t>(terminated_.size(), "terminated");
  std::vector<uint8_t> truncated = in.GetVector<uint8_t>(truncated_.size(), "truncated");
  std::vector<uint8_t> active = in.GetVector<uint8_t>(active_.size(), "active");

  // Replay every episode into scratch buffers; nothing of this pool changes until all of
  // them reproduce what was saved.
  std::vector<std::unique_ptr<Environment>> rebuilt(n);
  std::vector<float> s_obs(obs_per_env_), s_rewards(na);
  std::vector<uint8_t> s_terminated(na), s_truncated(na), s_active(na);
  const StepOutput scratch{s_obs, s_rewards, s_terminated, s_truncated, s_active};
  for (size_t i = 0; i < n; ++i) {
    auto fail = [&](const std::string& why) {
      return checkpoint::CheckpointError(
          fmt::format("{}: the actor state does not replay: env {} (episode seed {}, {} steps "
                      "logged): {}",
                      in.what(), i, episode_seeds[i], action_logs[i].size() / na, why));
    };
    Episode ep = source_->Make(episode_seeds[i]);
    auto env = std::make_unique<Environment>(std::move(ep.grid), ep.config, cache_);
    if (env->num_agents() != num_agents_ || env->window() != window_)
      throw fail("the episode has another agent count or observation window");
    env->Reset(scratch);
    const std::span<const int32_t> log = action_logs[i];
    for (size_t t = 0; t * na < log.size(); ++t) {
      if (env->done()) throw fail(fmt::format("the episode ended at step {}", t));
      env->Step(log.subspan(t * na, na), scratch);
    }
    if (env->done()) throw fail("the episode ended at its last logged step");
    if (!std::equal(s_obs.begin(), s_obs.end(), observations.begin() + i * obs_per_env_))
      throw fail("the replayed observations differ from the saved ones");
    if (!std::equal(s_active.begin(), s_active.end(), active.begin() + i * na))
      throw fail("the replayed active flags differ from the saved ones");
    rebuilt[i] = std::move(env);
  }
  envs_ = std::move(rebuilt);
  seed_rngs_ = std::move(seed_rngs);
  episode_seeds_ = std::move(episode_seeds);
  episodes_ = std::move(episodes);
  episode_done_ = std::move(episode_done);
  last_metrics_ = std::move(last_metrics);
  action_logs_ = std::move(action_logs);
  observations_ = std::move(observations);
  rewards_ = std::move(rewards);
  terminated_ = std::move(terminated);
  truncated_ = std::move(truncated);
  active_ = std::move(active);
}

}  // namespace srmt::env

// A rollout worker's environments: per-episode rebuild, auto-reset, contiguous buffers.
#include "actor/env_group.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "common/util/check.hpp"

namespace srmt::actor {

EnvGroup::EnvGroup(int num_envs, std::shared_ptr<const env::EpisodeSource> source, uint64_t seed,
                   env::DistanceCache* cache)
    : source_(std::move(source)), cache_(cache) {
  if (num_envs < 1)
    throw std::invalid_argument(fmt::format("EnvGroup: num_envs must be >= 1, got {}", num_envs));
  if (!source_) throw std::invalid_argument("EnvGroup: no episode source");
  for (int i = 0; i < num_envs; ++i) seed_rngs_.emplace_back(util::DeriveSeed(seed, uint64_t(i)));
  // The first episodes fix the sizes (later episodes are checked against them).
  for (int i = 0; i < num_envs; ++i) {
    episode_seeds_.push_back(seed_rngs_[size_t(i)].Next());
    env::Episode ep = source_->Make(episode_seeds_.back());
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
  last_metrics_.assign(e, rollout::EpisodeMetrics{});
  episodes_.assign(e, 0);
  action_logs_.assign(e, {});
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
  episode_seeds_[size_t(i)] = seed_rngs_[size_t(i)].Next();
  action_logs_[size_t(i)].clear();
  env::Episode ep = source_->Make(episode_seeds_[size_t(i)]);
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
    const auto act = actions.subspan(size_t(i) * a, a);
    action_logs_[size_t(i)].insert(action_logs_[size_t(i)].end(), act.begin(), act.end());
    e.Step(act, OutputOf(i));
    episode_done_[size_t(i)] = e.done() ? 1 : 0;
    if (e.done()) {
      last_metrics_[size_t(i)] = e.metrics();
      ++episodes_[size_t(i)];
      StartEpisode(i, /*write_step_fields=*/false);
    }
  }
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

void EnvGroup::SaveState(checkpoint::ByteWriter& out) const {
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

void EnvGroup::LoadState(checkpoint::ByteReader& in) {
  in.ExpectTag("ENVG");
  const int32_t e = in.Get<int32_t>(), a = in.Get<int32_t>();
  const uint64_t obs = in.Get<uint64_t>();
  if (e != num_envs() || a != num_agents_ || obs != obs_per_env_) {
    throw checkpoint::CheckpointError(fmt::format(
        "{}: environments of {} envs x {} agents ({} observation floats per env); this group "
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

  // Replay every episode into scratch buffers; nothing of this group changes until all of
  // them reproduce what was saved.
  std::vector<std::unique_ptr<env::Environment>> rebuilt(n);
  std::vector<float> s_obs(obs_per_env_), s_rewards(na);
  std::vector<uint8_t> s_terminated(na), s_truncated(na), s_active(na);
  const env::StepOutput scratch{s_obs, s_rewards, s_terminated, s_truncated, s_active};
  for (size_t i = 0; i < n; ++i) {
    auto fail = [&](const std::string& why) {
      return checkpoint::CheckpointError(
          fmt::format("{}: the actor state does not replay: env {} (episode seed {}, {} steps "
                      "logged): {}",
                      in.what(), i, episode_seeds[i], action_logs[i].size() / na, why));
    };
    env::Episode ep = source_->Make(episode_seeds[i]);
    auto env = std::make_unique<env::Environment>(std::move(ep.grid), ep.config, cache_);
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

}  // namespace srmt::actor

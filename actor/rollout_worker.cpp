// The rollout worker's step loop: inputs, one batched inference, sampling, env step, memory.
#include "actor/rollout_worker.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <stdexcept>
#include <string>

#include "common/model/action_sampling.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"

namespace srmt::actor {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

RolloutWorkerConfig RolloutWorkerConfigFrom(const config::Config& cfg, int num_envs,
                                            int num_actors) {
  RolloutWorkerConfig wc;
  wc.num_envs = num_envs;
  wc.rollout = int(cfg.sampling.rollout);
  wc.reward_scale = cfg.ppo.reward_scale;
  wc.reward_clip = cfg.ppo.reward_clip;
  wc.inference_threads = int(cfg.sampling.inference_threads);
  const int64_t experience = cfg.sampling.batch_size * cfg.sampling.num_batches_per_epoch;
  const int64_t per_round = int64_t(num_envs) * cfg.env.num_agents * wc.rollout * num_actors;
  wc.rollouts_per_version = cfg.sampling.async_rl ? 0 : (experience + per_round - 1) / per_round;
  return wc;
}

RolloutWorker::RolloutWorker(const RolloutWorkerConfig& config, const model::ModelConfig& model,
                             std::shared_ptr<const env::EpisodeSource> episodes,
                             rollout::ChunkSink* sink, rollout::WeightsSource* weights)
    : config_(config),
      model_(model),
      envs_(env::PoolConfig{config.num_envs, /*num_threads=*/1, util::DeriveSeed(config.seed, 0),
                            /*auto_reset=*/true},
            std::move(episodes)),
      memory_(config.num_envs, envs_.num_agents(), model.hidden_size, model.history_len),
      sink_(sink),
      weights_(weights),
      action_rng_(util::DeriveSeed(config.seed, 1)) {
  SRMT_CHECK(sink_ != nullptr);
  SRMT_CHECK(weights_ != nullptr);
  SRMT_CHECK_GE(config.rollout, 1);
  SRMT_CHECK_EQ(envs_.window(), model.obs_size);
  const size_t rows = size_t(memory_.rows()), h = size_t(model.hidden_size);
  logits_.assign(rows * model.num_actions, 0.0f);
  values_.assign(rows, 0.0f);
  new_memory_.assign(rows * h, 0.0f);
  encoding_.assign(rows * h, 0.0f);
  actions_.assign(rows, 0);
  chunks_.resize(size_t(config.num_envs));
}

rollout::ChunkShape RolloutWorker::chunk_shape() const {
  const model::ModelConfig& m = model_.config();
  return {config_.rollout, envs_.num_agents(), m.obs_channels, m.obs_size,
          m.hidden_size,   m.history_len,      m.num_actions};
}

rollout::RolloutTimings RolloutWorker::timings() const {
  std::lock_guard lock(stats_mu_);
  return timings_;
}

std::vector<rollout::EpisodeMetrics> RolloutWorker::DrainEpisodes() {
  std::lock_guard lock(stats_mu_);
  std::vector<rollout::EpisodeMetrics> out;
  out.swap(finished_);
  return out;
}

bool RolloutWorker::MustWaitForWeights() const {
  return version_ < 0 || weights_stale_ ||
         (config_.rollouts_per_version > 0 && rollouts_on_version_ >= config_.rollouts_per_version);
}

bool RolloutWorker::UpdateWeights(const std::atomic<bool>& stop,
                                  std::unique_lock<std::mutex>& rollout_lock) {
  std::shared_ptr<const rollout::WeightsSnapshot> snap;
  if (MustWaitForWeights()) {
    const auto t0 = Clock::now();
    snap = weights_->WaitNewer(version_, stop);
    std::lock_guard lock(stats_mu_);
    timings_.waiting += Seconds(t0, Clock::now());
  } else {
    snap = weights_->Newest();
  }
  if (stop.load()) return false;
  // Waiting happens outside the lock (SaveState may run meanwhile); the rollout starts here.
  rollout_lock = std::unique_lock(rollout_mu_);
  if (snap && snap->version > version_) {
    SRMT_CHECK_EQ(snap->params.size(), model_.params().size());
    std::copy(snap->params.begin(), snap->params.end(), model_.params().begin());
    version_ = snap->version;
    rollouts_on_version_ = 0;
    weights_stale_ = false;
  }
  return version_ >= 0 && !weights_stale_;
}

void RolloutWorker::RecordInputs(int t) {
  const int a_n = envs_.num_agents();
  const rollout::ChunkShape s = chunk_shape();
  const size_t obs_env = size_t(a_n) * s.obs_floats();
  const size_t mem_env = size_t(a_n) * s.hidden_size;
  const size_t hist_env = mem_env * s.history_len;
  for (int e = 0; e < envs_.num_envs(); ++e) {
    rollout::TrajectoryChunk& c = chunks_[size_t(e)];
    const auto obs = envs_.observations().subspan(size_t(e) * obs_env, obs_env);
    std::copy(obs.begin(), obs.end(), c.obs.begin() + size_t(t) * obs_env);
    const auto mem = memory_.memory().subspan(size_t(e) * mem_env, mem_env);
    // The shared memory of env e at step t: all its agents' memories, in agent order.
    std::copy(mem.begin(), mem.end(), c.shared_memory.begin() + size_t(t) * mem_env);
    const auto hist = memory_.history().subspan(size_t(e) * hist_env, hist_env);
    std::copy(hist.begin(), hist.end(), c.history.begin() + size_t(t) * hist_env);
    const auto first = memory_.first_step().subspan(size_t(e) * a_n, size_t(a_n));
    std::copy(first.begin(), first.end(), c.first_step.begin() + size_t(t) * a_n);
  }
}

bool RolloutWorker::CollectRollout(const std::atomic<bool>& stop) {
  const nn::ThreadCountScope threads(config_.inference_threads);
  std::unique_lock<std::mutex> rollout_lock;
  if (!UpdateWeights(stop, rollout_lock)) return false;
  const rollout::ChunkShape shape = chunk_shape();
  const int E = envs_.num_envs(), A = envs_.num_agents(), T = config_.rollout;
  const int N = shape.num_actions;
  for (int e = 0; e < E; ++e) {
    rollout::TrajectoryChunk& c = chunks_[size_t(e)];
    if (!(c.shape == shape)) c.Allocate(shape);
    c.worker_id = config_.worker_id;
    c.env_index = e;
    c.weights_version = version_;
  }
  const model::StepBatch<float> batch = memory_.Batch(envs_.observations().data());
  const model::StepOutputs<float> out{logits_.data(), values_.data(), new_memory_.data(),
                                      encoding_.data()};
  rollout::RolloutTimings local;
  std::vector<rollout::EpisodeMetrics> finished;
  std::vector<uint8_t> active_before(size_t(E) * A);
  for (int t = 0; t < T; ++t) {
    auto t0 = Clock::now();
    RecordInputs(t);
    auto t1 = Clock::now();
    model_.Infer(batch, out);
    auto t2 = Clock::now();
    std::copy(envs_.active().begin(), envs_.active().end(), active_before.begin());
    for (int e = 0; e < E; ++e) {
      rollout::TrajectoryChunk& c = chunks_[size_t(e)];
      for (int a = 0; a < A; ++a) {
        const size_t r = size_t(e) * A + a, k = size_t(t) * A + a;
        const float* lg = logits_.data() + r * N;
        const model::SampledAction s = model::SampleAction(lg, N, action_rng_);
        actions_[r] = s.action;
        c.actions[k] = s.action;
        c.log_probs[k] = s.log_prob;
        std::copy(lg, lg + N, c.logits.begin() + k * N);
        c.values[k] = values_[r];
        c.valids[k] = active_before[r];
      }
    }
    auto t3 = Clock::now();
    envs_.Step(actions_);
    auto t4 = Clock::now();
    for (int e = 0; e < E; ++e) {
      rollout::TrajectoryChunk& c = chunks_[size_t(e)];
      const bool ended = envs_.episode_done()[size_t(e)] != 0;
      for (int a = 0; a < A; ++a) {
        const size_t r = size_t(e) * A + a, k = size_t(t) * A + a;
        const double reward = double(envs_.rewards()[r]) * config_.reward_scale;
        c.rewards[k] = float(std::clamp(reward, -config_.reward_clip, config_.reward_clip));
        c.time_outs[k] = envs_.truncated()[r];
        c.dones[k] = (ended || envs_.terminated()[r] || envs_.truncated()[r]) ? 1 : 0;
      }
    }
    memory_.Update(new_memory_, encoding_);
    for (int e = 0; e < E; ++e) {
      if (envs_.episode_done()[size_t(e)]) {
        memory_.StartEpisode(e);
        finished.push_back(envs_.last_metrics()[size_t(e)]);
      }
    }
    auto t5 = Clock::now();
    local.assembly += Seconds(t0, t1) + Seconds(t2, t3) + Seconds(t4, t5);
    local.inference += Seconds(t1, t2);
    local.env += Seconds(t3, t4);
  }
  auto t6 = Clock::now();
  RecordInputs(T);
  local.assembly += Seconds(t6, Clock::now());
  local.env_steps = int64_t(E) * T;
  local.agent_steps = int64_t(E) * A * T;
  ++rollouts_on_version_;
  bool open = true;
  const auto p0 = Clock::now();
  for (int e = 0; e < E && open; ++e) {
    rollout::TrajectoryChunk c = chunks_[size_t(e)];
    c.sequence = sequence_++;
    open = sink_->Push(std::move(c));
    if (open) ++local.chunks;
  }
  local.pushing = Seconds(p0, Clock::now());
  std::lock_guard lock(stats_mu_);
  timings_ += local;  // local.waiting is 0: waiting is counted where it happens
  finished_.insert(finished_.end(), finished.begin(), finished.end());
  return open && !stop.load();
}

void RolloutWorker::SaveState(checkpoint::ByteWriter& out) const {
  std::lock_guard rollout_lock(rollout_mu_);
  out.PutTag("RWRK");
  out.Put<int32_t>(config_.worker_id);
  out.Put<int32_t>(config_.num_envs);
  out.Put<int32_t>(config_.rollout);
  for (uint64_t w : action_rng_.state()) out.Put(w);
  out.Put(version_);
  out.Put(rollouts_on_version_);
  out.Put(sequence_);
  {
    std::lock_guard lock(stats_mu_);
    for (double x :
         {timings_.env, timings_.inference, timings_.assembly, timings_.waiting, timings_.pushing})
      out.Put(x);
    for (int64_t x : {timings_.env_steps, timings_.agent_steps, timings_.chunks}) out.Put(x);
  }
  // A worker that will wait for newer weights needs none of its own: that keeps the state
  // small (the weights are the learner's previous version, which a resumed run replaces).
  const bool with_weights = !MustWaitForWeights();
  out.Put<uint8_t>(with_weights ? 1 : 0);
  if (with_weights) out.PutVector(model_.params());
  envs_.SaveState(out);
  memory_.SaveState(out);
}

void RolloutWorker::LoadState(checkpoint::ByteReader& in) {
  std::lock_guard rollout_lock(rollout_mu_);
  in.ExpectTag("RWRK");
  const int32_t id = in.Get<int32_t>(), e = in.Get<int32_t>(), t = in.Get<int32_t>();
  if (id != config_.worker_id || e != config_.num_envs || t != config_.rollout) {
    throw checkpoint::CheckpointError(
        in.what() + ": the state of worker " + std::to_string(id) + " (" + std::to_string(e) +
        " envs, rollout " + std::to_string(t) + ") does not fit worker " +
        std::to_string(config_.worker_id) + " (" + std::to_string(config_.num_envs) +
        " envs, rollout " + std::to_string(config_.rollout) + ")");
  }
  std::array<uint64_t, 4> rng;
  for (uint64_t& w : rng) w = in.Get<uint64_t>();
  const int64_t version = in.Get<int64_t>(), on_version = in.Get<int64_t>(),
                sequence = in.Get<int64_t>();
  rollout::RolloutTimings tm;
  for (double* x : {&tm.env, &tm.inference, &tm.assembly, &tm.waiting, &tm.pushing})
    *x = in.Get<double>();
  for (int64_t* x : {&tm.env_steps, &tm.agent_steps, &tm.chunks}) *x = in.Get<int64_t>();
  const bool with_weights = in.Get<uint8_t>() != 0;
  std::vector<float> params;
  if (with_weights) params = in.GetVector<float>(model_.params().size(), "worker weights");
  envs_.LoadState(in);
  memory_.LoadState(in);
  try {
    action_rng_.set_state(rng);
  } catch (const std::invalid_argument& err) {
    throw checkpoint::CheckpointError(in.what() + ": " + err.what());
  }
  version_ = version;
  rollouts_on_version_ = on_version;
  sequence_ = sequence;
  if (with_weights) std::copy(params.begin(), params.end(), model_.params().begin());
  weights_stale_ = !with_weights && version_ >= 0;
  std::lock_guard lock(stats_mu_);
  timings_ = tm;
  finished_.clear();
}

void RolloutWorker::Run(const std::atomic<bool>& stop) {
  while (CollectRollout(stop)) {
  }
}

}  // namespace srmt::actor

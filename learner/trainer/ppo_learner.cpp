// One PPO update over gathered chunks: layout into trajectories, bootstrap values, GAE,
// minibatch SGD through the model's chunked TrainStep.
#include "learner/trainer/ppo_learner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "common/util/check.hpp"
#include "learner/core/from_config.hpp"
#include "learner/core/minibatches.hpp"
#include "learner/core/policy_lag.hpp"
#include "learner/core/value_ranges.hpp"

namespace srmt::learner {

namespace {

// The model projects every shared-memory set of a batch to keys and values, so a batch gets
// only the sets its rows use. Set g is step g % (T+1) of chunk g / (T+1); `group` is
// renumbered in place to indices into `compact` (sets, A, H).
int64_t CompactSharedMemory(std::vector<int32_t>& group,
                            const std::vector<rollout::TrajectoryChunk>& chunks, int64_t steps1,
                            int64_t set_floats, std::vector<float>& compact,
                            std::vector<int32_t>& remap) {
  std::fill(remap.begin(), remap.end(), -1);
  int64_t used = 0;
  for (int32_t& g : group) {
    if (remap[size_t(g)] < 0) {
      remap[size_t(g)] = int32_t(used);
      if (int64_t(compact.size()) < (used + 1) * set_floats)
        compact.resize(size_t((used + 1) * set_floats));
      const rollout::TrajectoryChunk& ch = chunks[size_t(g / steps1)];
      std::copy_n(ch.shared_memory.begin() + (g % steps1) * set_floats, set_floats,
                  compact.begin() + used * set_floats);
      ++used;
    }
    g = remap[size_t(g)];
  }
  return used;
}

}  // namespace

PpoLearnerConfig PpoLearnerConfigFrom(const config::Config& c) {
  PpoLearnerConfig p;
  p.batch_size = c.sampling.batch_size;
  p.num_batches_per_epoch = c.sampling.num_batches_per_epoch;
  p.num_epochs = c.sampling.num_epochs;
  p.recurrence = c.sampling.recurrence;
  p.shuffle_minibatches = c.sampling.shuffle_minibatches;
  p.max_policy_lag = c.sampling.max_policy_lag;
  p.max_grad_norm = c.optimizer.max_grad_norm;
  p.adam.eps = c.optimizer.adam_eps;
  p.adam.beta1 = c.optimizer.adam_beta1;
  p.adam.beta2 = c.optimizer.adam_beta2;
  p.adam.lr = c.optimizer.learning_rate;
  p.loss = PpoLossConfigFrom(c);
  p.advantages = AdvantagesConfigFrom(c);
  p.lr = LrSchedulerConfigFrom(c);
  p.normalize_returns = c.ppo.normalize_returns;
  p.seed = uint64_t(c.experiment.seed);
  return p;
}

PpoLearner::PpoLearner(const model::ModelConfig& model, const PpoLearnerConfig& config)
    : config_(config),
      model_(model),
      adam_(int64_t(model_.params().size())),
      scheduler_(config.lr),
      rng_(config.seed) {
  SRMT_CHECK_GE(config.batch_size, 1);
  SRMT_CHECK_GE(config.num_batches_per_epoch, 1);
  SRMT_CHECK_GE(config.num_epochs, 1);
  SRMT_CHECK_GE(config.max_policy_lag, 1);
  model_.InitWeights(config.seed);
}

int64_t PpoLearner::held_samples() const {
  int64_t n = 0;
  for (const auto& c : held_) n += c.num_samples();
  return n;
}

void PpoLearner::DropStale() {
  auto stale = [&](const rollout::TrajectoryChunk& c) {
    return TooStale(version_, c.weights_version, config_.max_policy_lag);
  };
  for (const auto& c : held_) {
    if (stale(c)) {
      ++dropped_chunks_;
      dropped_samples_ += c.num_samples();
    }
  }
  std::erase_if(held_, stale);
}

bool PpoLearner::Add(rollout::TrajectoryChunk chunk) {
  chunk.CheckSizes();
  const rollout::ChunkShape& s = chunk.shape;
  const model::ModelConfig& m = model_.config();
  if (s.obs_channels != m.obs_channels || s.obs_size != m.obs_size ||
      s.hidden_size != m.hidden_size || s.history_len != m.history_len ||
      s.num_actions != m.num_actions) {
    throw std::invalid_argument("PpoLearner::Add: chunk shape does not match the model");
  }
  if (!held_.empty() && !(held_.front().shape == s))
    throw std::invalid_argument("PpoLearner::Add: chunks of different shapes");
  if (config_.experience_size() % s.num_samples() != 0) {
    throw std::invalid_argument(fmt::format(
        "sampling.batch_size * sampling.num_batches_per_epoch = {} must be a multiple of the "
        "chunk's rollout * num_agents = {}",
        config_.experience_size(), s.num_samples()));
  }
  if (TooStale(version_, chunk.weights_version, config_.max_policy_lag)) {
    ++dropped_chunks_;
    dropped_samples_ += chunk.num_samples();
    return false;
  }
  for (const auto& [name, v] :
       {std::pair<const char*, const std::vector<float>*>{"observations", &chunk.obs},
        {"memory", &chunk.memory},
        {"history", &chunk.history},
        {"shared_memory", &chunk.shared_memory},
        {"log_probs", &chunk.log_probs},
        {"logits", &chunk.logits},
        {"values", &chunk.values},
        {"rewards", &chunk.rewards}}) {
    if (auto bad = OutOfRange(name, *v)) {
      ++refused_chunks_;
      last_refusal_ = std::move(*bad);
      return false;
    }
  }
  held_.push_back(std::move(chunk));
  return true;
}

bool PpoLearner::Ready() const { return held_samples() >= config_.experience_size(); }

namespace {

double GradNorm(const float* g, int64_t n) {
  double s = 0.0;
  for (int64_t i = 0; i < n; ++i) s += double(g[i]) * double(g[i]);
  return std::sqrt(s);
}

}  // namespace

TrainStats PpoLearner::Train() {
  const auto t_begin = std::chrono::steady_clock::now();
  DropStale();
  SRMT_CHECK(Ready(), "PpoLearner::Train needs experience_size samples");
  // A fixed order of the experience, whatever order the workers' chunks arrived in, so that a
  // run with fixed seeds is reproducible: rollout by rollout, the workers interleaved, as
  // they usually arrive (a worker-major order makes each contiguous minibatch one worker's
  // consecutive steps, which learned markedly worse).
  std::stable_sort(held_.begin(), held_.end(), [](const auto& a, const auto& b) {
    return std::tie(a.weights_version, a.sequence, a.worker_id) <
           std::tie(b.weights_version, b.sequence, b.worker_id);
  });
  const rollout::ChunkShape s = held_.front().shape;
  const int64_t T = s.rollout, A = s.num_agents, H = s.hidden_size, L = s.history_len;
  const int64_t N = s.num_actions, O = s.obs_floats();
  const int64_t num_chunks = config_.experience_size() / s.num_samples();
  const int64_t K = num_chunks * A;  // trajectories (chunk, agent) of T steps
  const int64_t rows = K * T;        // sample i = k * T + t, k = chunk * A + agent

  // The update's chunks; model inputs are read from them in place: trajectory k = c*A + a at
  // step t is element t*A + a of chunk c, its shared-memory set c*(T+1) + t.
  std::vector<rollout::TrajectoryChunk> chunks(std::make_move_iterator(held_.begin()),
                                               std::make_move_iterator(held_.begin() + num_chunks));
  held_.erase(held_.begin(), held_.begin() + num_chunks);
  auto gather_inputs = [&](int64_t k, int64_t t, int64_t j, float* obs,  // (rows,C,m,m)
                           float* memory,                                // (rows,H)
                           float* history,                               // (rows,L,H)
                           uint8_t* first, int32_t* group) {             // (rows)
    const int64_t c = k / A, src = t * A + k % A;
    const rollout::TrajectoryChunk& ch = chunks[size_t(c)];
    std::copy_n(ch.obs.begin() + src * O, O, obs + j * O);
    std::copy_n(ch.memory.begin() + src * H, H, memory + j * H);
    std::copy_n(ch.history.begin() + src * L * H, L * H, history + j * L * H);
    first[j] = ch.first_step[size_t(src)];
    group[j] = int32_t(c * (T + 1) + t);
  };
  std::vector<float> b_shared, mb_shared;  // (sets,A,H) the sets a batch uses
  std::vector<int32_t> remap(static_cast<size_t>(num_chunks * (T + 1)));

  // Per-sample fields, trajectory-major: sample i = k*T + t; values carry the bootstrap
  // column (K,T+1).
  std::vector<int32_t> actions(static_cast<size_t>(rows));
  std::vector<float> old_log_probs(static_cast<size_t>(rows));
  std::vector<float> rewards(static_cast<size_t>(rows));
  std::vector<float> old_logits(static_cast<size_t>(rows * N));  // (K,T,N)
  std::vector<float> values(static_cast<size_t>(K * (T + 1)));   // (K,T+1)
  std::vector<uint8_t> dones(static_cast<size_t>(rows));
  std::vector<uint8_t> time_outs(static_cast<size_t>(rows));
  std::vector<uint8_t> valids(static_cast<size_t>(rows));
  for (int64_t k = 0; k < K; ++k) {
    const rollout::TrajectoryChunk& ch = chunks[size_t(k / A)];
    for (int64_t t = 0; t < T; ++t) {
      const int64_t src = t * A + k % A, i = k * T + t;
      actions[size_t(i)] = ch.actions[size_t(src)];
      old_log_probs[size_t(i)] = ch.log_probs[size_t(src)];
      std::copy_n(ch.logits.begin() + src * N, N, old_logits.begin() + i * N);
      values[size_t(k * (T + 1) + t)] = ch.values[size_t(src)];
      rewards[size_t(i)] = ch.rewards[size_t(src)];
      dones[size_t(i)] = ch.dones[size_t(src)];
      time_outs[size_t(i)] = ch.time_outs[size_t(src)];
      valids[size_t(i)] = ch.valids[size_t(src)];
    }
  }

  // Bootstrap values: the current weights on each trajectory's step-T state (SF).
  {
    std::vector<float> b_obs(static_cast<size_t>(K * O)), b_mem(static_cast<size_t>(K * H));
    std::vector<float> b_hist(static_cast<size_t>(K * L * H));
    std::vector<uint8_t> b_first(static_cast<size_t>(K));
    std::vector<int32_t> b_group(static_cast<size_t>(K));
    for (int64_t k = 0; k < K; ++k)
      gather_inputs(k, T, k, b_obs.data(), b_mem.data(), b_hist.data(), b_first.data(),
                    b_group.data());
    std::vector<float> b_value(static_cast<size_t>(K)), b_logits(static_cast<size_t>(K * N));
    const int64_t b_sets = CompactSharedMemory(b_group, chunks, T + 1, A * H, b_shared, remap);
    model::StepBatch<float> b{
        K, b_obs.data(),  b_mem.data(), b_hist.data(), b_first.data(), b_shared.data(), b_sets,
        A, b_group.data()};
    model_.Infer(b, {b_logits.data(), b_value.data(), nullptr, nullptr});
    for (int64_t k = 0; k < K; ++k) values[size_t(k * (T + 1) + T)] = b_value[size_t(k)];
  }

  std::vector<float> advantages(static_cast<size_t>(rows)),
      returns(static_cast<size_t>(rows));  // (K,T)
  const RunningMeanStd normalizer_before = returns_normalizer_;
  compute_advantages_returns(advantages.data(), returns.data(), rewards.data(), dones.data(),
                             time_outs.data(), values.data(), valids.data(), config_.advantages,
                             config_.normalize_returns ? &returns_normalizer_ : nullptr, K, T);

  TrainStats st;
  st.samples = rows;
  // Finite but extreme inputs (a hostile or broken actor) can overflow here; such an update
  // is refused as a whole and changes nothing.
  for (const auto& [name, v] :
       {std::pair<const char*, const std::vector<float>*>{"values", &values},
        {"advantages", &advantages},
        {"returns", &returns}}) {
    const auto bad = std::find_if(v->begin(), v->end(), [](float x) { return !std::isfinite(x); });
    if (bad != v->end()) {
      returns_normalizer_ = normalizer_before;
      st.refused = true;
      st.refusal = fmt::format("{}[{}] = {}", name, bad - v->begin(), *bad);
      st.version = version_;
      st.lr = scheduler_.lr();
      st.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
      return st;
    }
  }
  int64_t num_valid = 0;
  double vsum = 0.0, asum = 0.0;
  for (int64_t i = 0; i < rows; ++i) {
    if (!valids[size_t(i)]) continue;
    ++num_valid;
    vsum += values[size_t((i / T) * (T + 1) + i % T)];
    asum += advantages[size_t(i)];
  }
  st.valid_samples = num_valid;
  st.value_mean = num_valid ? vsum / double(num_valid) : 0.0;
  st.advantage_mean = num_valid ? asum / double(num_valid) : 0.0;

  // Minibatch buffers.
  const int64_t B = config_.batch_size;
  std::vector<float> mb_obs(static_cast<size_t>(B * O)), mb_mem(static_cast<size_t>(B * H)),
      mb_hist(static_cast<size_t>(B * L * H));
  std::vector<uint8_t> mb_first(static_cast<size_t>(B)), mb_valid(static_cast<size_t>(B));
  std::vector<int32_t> mb_group(static_cast<size_t>(B)), mb_actions(static_cast<size_t>(B));
  std::vector<float> mb_lp(static_cast<size_t>(B)), mb_logits(static_cast<size_t>(B * N)),
      mb_values(static_cast<size_t>(B));
  std::vector<float> mb_adv(static_cast<size_t>(B)), mb_ret(static_cast<size_t>(B));
  const int64_t trainable = model_.trainable_prefix();
  st.prepare_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  scheduler_.BeginTrainingIteration();
  double kl_sum = 0.0;
  int64_t num_minibatches = 0;
  for (int64_t epoch = 0; epoch < config_.num_epochs; ++epoch) {
    const auto minibatches =
        make_minibatches(rows, B, config_.recurrence, config_.shuffle_minibatches, rng_);
    for (const auto& idx : minibatches) {
      SRMT_CHECK_EQ(int64_t(idx.size()), B);
      for (int64_t j = 0; j < B; ++j) {
        const int64_t i = idx[size_t(j)], k = i / T, t = i % T;
        gather_inputs(k, t, j, mb_obs.data(), mb_mem.data(), mb_hist.data(), mb_first.data(),
                      mb_group.data());
        mb_actions[size_t(j)] = actions[size_t(i)];
        mb_lp[size_t(j)] = old_log_probs[size_t(i)];
        std::copy_n(old_logits.begin() + i * N, N, mb_logits.begin() + j * N);
        mb_values[size_t(j)] = values[size_t(k * (T + 1) + t)];
        mb_adv[size_t(j)] = advantages[size_t(i)];
        mb_ret[size_t(j)] = returns[size_t(i)];
        mb_valid[size_t(j)] = valids[size_t(i)];
      }
      const int64_t mb_sets = CompactSharedMemory(mb_group, chunks, T + 1, A * H, mb_shared, remap);
      const PpoAdvantageNorm norm = ppo_advantage_norm(mb_adv.data(), mb_valid.data(), B);
      // Each chunk's sums are kept by its first row and added in row order afterwards: the
      // workers finish in any order, and floating-point sums in arrival order would make the
      // KL (and so the adaptive lr) differ in the last bits from run to run.
      std::vector<std::pair<int64_t, PpoLossSums>> parts;
      std::mutex parts_mu;
      auto loss = [&](int64_t r0, int64_t n, const float* logits, const float* value,
                      float* d_logits, float* d_value) {
        std::fill_n(d_logits, n * N, 0.0f);
        std::fill_n(d_value, n, 0.0f);
        PpoLossSums part;
        ppo_loss_chunk_forward_backward(
            part, d_logits, d_value, logits, value, mb_actions.data() + r0, mb_lp.data() + r0,
            mb_logits.data() + r0 * N, mb_values.data() + r0, mb_adv.data() + r0,
            mb_ret.data() + r0, mb_valid.data() + r0, norm, config_.loss, n, N);
        std::lock_guard lock(parts_mu);
        parts.emplace_back(r0, part);
      };
      model::StepBatch<float> batch{B,
                                    mb_obs.data(),
                                    mb_mem.data(),
                                    mb_hist.data(),
                                    mb_first.data(),
                                    mb_shared.data(),
                                    mb_sets,
                                    A,
                                    mb_group.data()};
      model_.ZeroGrads();
      model_.TrainStep(batch, loss, config_.dropout, &rng_);
      std::sort(parts.begin(), parts.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      PpoLossSums sums;
      for (const auto& [r0, part] : parts) {
        if (part.num_valid == 0) continue;
        if (sums.num_valid == 0) {
          sums.kl_max = part.kl_max;
          sums.ratio_min = part.ratio_min;
          sums.ratio_max = part.ratio_max;
        } else {
          sums.kl_max = std::max(sums.kl_max, part.kl_max);
          sums.ratio_min = std::min(sums.ratio_min, part.ratio_min);
          sums.ratio_max = std::max(sums.ratio_max, part.ratio_max);
        }
        sums.policy += part.policy;
        sums.value += part.value;
        sums.entropy += part.entropy;
        sums.kl += part.kl;
        sums.clipped += part.clipped;
        sums.ratio_dev += part.ratio_dev;
        sums.num_valid += part.num_valid;
      }
      st.loss = ppo_loss_stats(sums, norm, config_.loss);
      st.grad_norm =
          config_.max_grad_norm > 0
              ? nn::clip_grad_norm(model_.grads().data(), trainable, config_.max_grad_norm)
              : GradNorm(model_.grads().data(), trainable);
      if (!std::isfinite(st.loss.loss) || !std::isfinite(st.grad_norm)) {
        // Not applied: the weights keep their last good values.
        if (st.skipped_minibatches++ == 0) {
          st.refusal = fmt::format("loss {} gradient norm {}", st.loss.loss, st.grad_norm);
        }
        continue;
      }
      nn::AdamConfig adam = config_.adam;
      adam.lr = masked_learning_rate(scheduler_.lr(), rows, rows - num_valid);
      adam_.Step(model_.params().data(), model_.grads().data(), trainable, adam);
      scheduler_.AfterMinibatch(st.loss.kl_divergence);
      kl_sum += st.loss.kl_divergence;
      ++num_minibatches;
    }
    scheduler_.AfterEpoch();
  }
  if (num_minibatches == 0) {
    // Every step skipped: nothing changed, so no new version (and no new returns statistics).
    returns_normalizer_ = normalizer_before;
    st.refused = true;
    st.version = version_;
    st.lr = scheduler_.lr();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    return st;
  }
  ++version_;
  st.version = version_;
  st.kl_mean = num_minibatches ? kl_sum / double(num_minibatches) : 0.0;
  st.lr = scheduler_.lr();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return st;
}

PpoLearnerState PpoLearner::ExportState() const {
  PpoLearnerState s;
  s.params = model_.params();
  // nn::Adam offers its moments only through non-const accessors; they are only read here.
  auto& adam = const_cast<nn::Adam<float>&>(adam_);
  s.adam_m = adam.m();
  s.adam_v = adam.v();
  s.adam_step = adam_.step();
  s.scheduler = scheduler_.ToJson();
  s.returns_normalizer = returns_normalizer_.state();
  std::ostringstream rng;
  rng << rng_;
  s.rng = rng.str();
  s.version = version_;
  s.dropped_chunks = dropped_chunks_;
  s.dropped_samples = dropped_samples_;
  s.held_chunks = int64_t(held_.size());
  s.held_samples = held_samples();
  return s;
}

void PpoLearner::ImportState(const PpoLearnerState& s) {
  const size_t n = model_.params().size();
  if (s.params.size() != n || s.adam_m.size() != n || s.adam_v.size() != n) {
    throw std::invalid_argument(
        fmt::format("learner state: {} parameters and Adam moments of {} and {}, the model has {}",
                    s.params.size(), s.adam_m.size(), s.adam_v.size(), n));
  }
  if (s.adam_step < 0 || s.version < 0 || s.dropped_chunks < 0 || s.dropped_samples < 0 ||
      s.held_chunks < 0 || s.held_samples < 0)
    throw std::invalid_argument("learner state: a negative step, version or counter");
  LrScheduler scheduler(config_.lr);
  scheduler.LoadJson(s.scheduler);
  RunningMeanStd normalizer = returns_normalizer_;
  normalizer.set_state(s.returns_normalizer);
  std::mt19937_64 rng;
  std::istringstream rng_text(s.rng);
  rng_text >> rng;
  if (rng_text.fail()) throw std::invalid_argument("learner state: malformed generator state");
  std::copy(s.params.begin(), s.params.end(), model_.params().begin());
  adam_.m() = s.adam_m;
  adam_.v() = s.adam_v;
  adam_.set_step(s.adam_step);
  scheduler_ = std::move(scheduler);
  returns_normalizer_ = normalizer;
  rng_ = rng;
  version_ = s.version;
  // Chunks held after an update were collected with the previous weights: with
  // max_policy_lag 1 (every shipped config) the next update drops them anyway, so a resumed
  // learner counts them as dropped instead of saving them. With a larger lag this loses
  // those samples, which changes nothing but their use in the next update.
  dropped_chunks_ = s.dropped_chunks + s.held_chunks;
  dropped_samples_ = s.dropped_samples + s.held_samples;
  held_.clear();
}

}  // namespace srmt::learner

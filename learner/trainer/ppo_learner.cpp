// One PPO update over gathered chunks: layout into trajectories, bootstrap values, GAE,
// minibatch SGD through the model's chunked TrainStep.
#include "learner/trainer/ppo_learner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include "common/model/checkpoint.hpp"
#include "common/util/check.hpp"
#include "learner/core/from_config.hpp"
#include "learner/core/minibatches.hpp"
#include "learner/core/policy_lag.hpp"
#include "learner/core/value_ranges.hpp"
#include "learner/trainer/data_parallel.hpp"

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
  p.chunk_rows = c.sampling.learner_chunk_rows;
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

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The inputs of one model batch of `rows` rows, gathered from the chunks.
struct BatchInputs {
  BatchInputs(int64_t rows, int64_t O, int64_t H, int64_t L)
      : obs(size_t(rows * O)),
        memory(size_t(rows * H)),
        history(size_t(rows * L * H)),
        first(size_t(rows)),
        group(size_t(rows)) {}
  std::vector<float> obs;      // (rows,C,m,m)
  std::vector<float> memory;   // (rows,H)
  std::vector<float> history;  // (rows,L,H)
  std::vector<uint8_t> first;  // (rows)
  std::vector<int32_t> group;  // (rows) the row's shared-memory set
  std::vector<float> shared;   // (sets,A,H) the sets the batch uses
  int64_t sets = 0;
};

// One update's experience, trajectory-major: trajectory k = c*A + a is agent a of chunk c,
// sample i = k*T + t; `values` carries the bootstrap column (K,T+1). Model inputs stay in the
// chunks and are gathered per batch: trajectory k at step t is element t*A + a of chunk c, its
// shared-memory set c*(T+1) + t.
struct Experience {
  Experience(std::vector<rollout::TrajectoryChunk> taken, const rollout::ChunkShape& s)
      : chunks(std::move(taken)),
        T(s.rollout),
        A(s.num_agents),
        H(s.hidden_size),
        L(s.history_len),
        N(s.num_actions),
        O(s.obs_floats()),
        K(int64_t(chunks.size()) * A),
        rows(K * T),
        remap(size_t(int64_t(chunks.size()) * (T + 1))),
        actions(size_t(rows)),
        old_log_probs(size_t(rows)),
        rewards(size_t(rows)),
        old_logits(size_t(rows * N)),
        values(size_t(K * (T + 1))),
        dones(size_t(rows)),
        time_outs(size_t(rows)),
        valids(size_t(rows)),
        advantages(size_t(rows)),
        returns(size_t(rows)) {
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
  }

  // Trajectory k's model inputs at step t into row j of `b`.
  void GatherInputs(int64_t k, int64_t t, int64_t j, BatchInputs& b) const {
    const int64_t c = k / A, src = t * A + k % A;
    const rollout::TrajectoryChunk& ch = chunks[size_t(c)];
    std::copy_n(ch.obs.begin() + src * O, O, b.obs.begin() + j * O);
    // An agent's own memory is its row of the step's shared memory (the same bytes).
    std::copy_n(ch.shared_memory.begin() + src * H, H, b.memory.begin() + j * H);
    std::copy_n(ch.history.begin() + src * L * H, L * H, b.history.begin() + j * L * H);
    b.first[size_t(j)] = ch.first_step[size_t(src)];
    b.group[size_t(j)] = int32_t(c * (T + 1) + t);
  }

  // The model projects every shared-memory set of a batch to keys and values, so a batch gets
  // only the sets its rows use: `b.group` is renumbered to indices into `b.shared`.
  void CompactSharedMemory(BatchInputs& b) {
    b.sets = srmt::learner::CompactSharedMemory(b.group, chunks, T + 1, A * H, b.shared, remap);
  }

  model::StepBatch<float> Batch(BatchInputs& b, int64_t n) const {
    return {n,
            b.obs.data(),
            b.memory.data(),
            b.history.data(),
            b.first.data(),
            b.shared.data(),
            b.sets,
            A,
            b.group.data()};
  }

  // The behaviour value of sample i.
  float value(int64_t i) const { return values[size_t((i / T) * (T + 1) + i % T)]; }

  std::vector<rollout::TrajectoryChunk> chunks;
  int64_t T, A, H, L, N, O;
  int64_t K;                   // trajectories (chunk, agent) of T steps
  int64_t rows;                // samples
  std::vector<int32_t> remap;  // (chunks * (T+1)) CompactSharedMemory's scratch
  std::vector<int32_t> actions;
  std::vector<float> old_log_probs, rewards;
  std::vector<float> old_logits;  // (K,T,N)
  std::vector<float> values;      // (K,T+1)
  std::vector<uint8_t> dones, time_outs, valids;
  std::vector<float> advantages, returns;  // (K,T)
};

// Bootstrap values: `model` on each trajectory's step-T state (Sample Factory).
void BootstrapValues(model::SrmtModel<float>& model, Experience& x, int shares) {
  BatchInputs b(x.K, x.O, x.H, x.L);
  for (int64_t k = 0; k < x.K; ++k) x.GatherInputs(k, x.T, k, b);
  std::vector<float> value(size_t(x.K)), logits(size_t(x.K * x.N));
  x.CompactSharedMemory(b);
  model.Infer(x.Batch(b, x.K), {logits.data(), value.data(), nullptr, nullptr}, shares);
  for (int64_t k = 0; k < x.K; ++k) x.values[size_t(k * (x.T + 1) + x.T)] = value[size_t(k)];
}

// The first non-finite value, advantage or return ("name[i] = v"); empty when all are finite.
std::string FirstNonFiniteTarget(const Experience& x) {
  for (const auto& [name, v] :
       {std::pair<const char*, const std::vector<float>*>{"values", &x.values},
        {"advantages", &x.advantages},
        {"returns", &x.returns}}) {
    const auto bad = std::find_if(v->begin(), v->end(), [](float f) { return !std::isfinite(f); });
    if (bad != v->end()) return fmt::format("{}[{}] = {}", name, bad - v->begin(), *bad);
  }
  return {};
}

// A minibatch's per-sample fields (the model inputs are in BatchInputs).
struct MinibatchTargets {
  explicit MinibatchTargets(int64_t B, int64_t N)
      : actions(size_t(B)),
        log_probs(size_t(B)),
        logits(size_t(B * N)),
        values(size_t(B)),
        advantages(size_t(B)),
        returns(size_t(B)),
        valids(size_t(B)) {}
  std::vector<int32_t> actions;
  std::vector<float> log_probs, logits, values, advantages, returns;
  std::vector<uint8_t> valids;
};

void GatherMinibatch(const Experience& x, const std::vector<int64_t>& idx, BatchInputs& in,
                     MinibatchTargets& out) {
  for (int64_t j = 0; j < int64_t(idx.size()); ++j) {
    const int64_t i = idx[size_t(j)], k = i / x.T, t = i % x.T;
    x.GatherInputs(k, t, j, in);
    out.actions[size_t(j)] = x.actions[size_t(i)];
    out.log_probs[size_t(j)] = x.old_log_probs[size_t(i)];
    std::copy_n(x.old_logits.begin() + i * x.N, x.N, out.logits.begin() + j * x.N);
    out.values[size_t(j)] = x.values[size_t(k * (x.T + 1) + t)];
    out.advantages[size_t(j)] = x.advantages[size_t(i)];
    out.returns[size_t(j)] = x.returns[size_t(i)];
    out.valids[size_t(j)] = x.valids[size_t(i)];
  }
}

// Data parallel: every rank's loss parts, merged in row order as one process merges its own.
PpoLossSums GatherLossSums(DataParallel& parallel, const RowOrderedLossSums& mine) {
  struct Part {
    int64_t row;
    PpoLossSums sums;
  };
  static_assert(std::is_trivially_copyable_v<Part>);
  std::vector<Part> parts;
  for (const auto& [row, sums] : mine.Parts()) parts.push_back({row, sums});
  std::vector<uint8_t> bytes(parts.size() * sizeof(Part));
  if (!parts.empty()) std::memcpy(bytes.data(), parts.data(), bytes.size());
  RowOrderedLossSums all;
  for (const auto& from : parallel.AllGather(bytes)) {
    SRMT_CHECK(from.size() % sizeof(Part) == 0, "data parallel: a rank's loss parts");
    for (size_t i = 0; i < from.size(); i += sizeof(Part)) {
      Part p;
      std::memcpy(&p, from.data() + i, sizeof p);
      all.Add(p.row, p.sums);
    }
  }
  return all.Total();
}

// Data parallel: every rank must hold the same weights after an update.
void CheckRanksAgree(DataParallel& parallel, const std::vector<float>& params, int64_t version) {
  const uint64_t mine = BitsDigest(params);
  std::vector<uint8_t> bytes(sizeof mine);
  std::memcpy(bytes.data(), &mine, sizeof mine);
  const auto all = parallel.AllGather(bytes);
  for (int r = 0; r < int(all.size()); ++r) {
    uint64_t theirs = 0;
    std::memcpy(&theirs, all[size_t(r)].data(), sizeof theirs);
    if (theirs != mine) {
      throw std::runtime_error(fmt::format(
          "data parallel: rank {}'s weights differ from rank {}'s after the update from version "
          "{} (digests {:016x} and {:016x}); the ranks must run the same build and config",
          r, parallel.rank(), version, theirs, mine));
    }
  }
}

}  // namespace

std::vector<rollout::TrajectoryChunk> PpoLearner::TakeExperience() {
  // A fixed order of the experience, whatever order the workers' chunks arrived in, so that a
  // run with fixed seeds is reproducible: rollout by rollout, the workers interleaved, as
  // they usually arrive (a worker-major order makes each contiguous minibatch one worker's
  // consecutive steps, which learned markedly worse).
  std::stable_sort(held_.begin(), held_.end(), [](const auto& a, const auto& b) {
    return std::tie(a.weights_version, a.sequence, a.worker_id) <
           std::tie(b.weights_version, b.sequence, b.worker_id);
  });
  const int64_t num_chunks = config_.experience_size() / held_.front().shape.num_samples();
  std::vector<rollout::TrajectoryChunk> taken(std::make_move_iterator(held_.begin()),
                                              std::make_move_iterator(held_.begin() + num_chunks));
  held_.erase(held_.begin(), held_.begin() + num_chunks);
  return taken;
}

TrainStats PpoLearner::Train() {
  const auto t_begin = std::chrono::steady_clock::now();
  SRMT_CHECK(!parallel() || parallel_->rank() == 0, "PpoLearner::Train on rank {}: Follow",
             parallel_ ? parallel_->rank() : 0);
  DropStale();
  SRMT_CHECK(Ready(), "PpoLearner::Train needs experience_size samples");
  std::vector<rollout::TrajectoryChunk> taken = TakeExperience();
  if (parallel()) {
    // The experience in messages of about 64 MB (a lifelong update's is some GB).
    constexpr int64_t kMessageBytes = int64_t(64) << 20;
    const int64_t per_message = std::max<int64_t>(
        1, kMessageBytes / std::max<int64_t>(1, rollout::ChunkBytes(taken.front().shape)));
    for (size_t at = 0; at < taken.size(); at += size_t(per_message)) {
      const size_t end = std::min(taken.size(), at + size_t(per_message));
      Send(EncodeChunks({taken.begin() + at, taken.begin() + end}));
    }
    Send({uint8_t(ParallelCommand::kTrain)});
  }
  return TrainOn(std::move(taken), t_begin);
}

bool PpoLearner::parallel() const { return parallel_ != nullptr; }

void PpoLearner::Send(std::vector<uint8_t> message) {
  SRMT_CHECK(parallel() && parallel_->rank() == 0, "only rank 0 leads the other ranks");
  parallel_->Broadcast(message);
}

void PpoLearner::SetDataParallel(DataParallel* parallel, int workers) {
  SRMT_CHECK(workers > 0, "data parallel: {} workers on this rank", workers);
  if (!parallel || parallel->size() == 1) {
    parallel_ = nullptr;
    return;
  }
  std::vector<uint8_t> mine(sizeof(int32_t));
  const int32_t w = workers;
  std::memcpy(mine.data(), &w, sizeof w);
  const auto all = parallel->AllGather(mine);
  int first = 0, total = 0;
  for (int r = 0; r < int(all.size()); ++r) {
    int32_t n = 0;
    SRMT_CHECK(all[size_t(r)].size() == sizeof n, "data parallel: rank {}'s worker count", r);
    std::memcpy(&n, all[size_t(r)].data(), sizeof n);
    if (r < parallel->rank()) first += n;
    total += n;
  }
  SRMT_CHECK(total <= config_.batch_size, "data parallel: {} workers for minibatches of {} rows",
             total, config_.batch_size);
  parallel_ = parallel;
  first_worker_ = first;
  local_workers_ = workers;
  total_workers_ = total;
}

void PpoLearner::ShareState() {
  if (parallel()) Send(EncodeState(ExportState()));
}

void PpoLearner::ReleaseFollowers() {
  if (parallel()) Send({uint8_t(ParallelCommand::kStop)});
}

int64_t PpoLearner::Follow() {
  SRMT_CHECK(parallel() && parallel_->rank() > 0, "PpoLearner::Follow is for ranks > 0");
  int64_t updates = 0;
  std::vector<rollout::TrajectoryChunk> experience;
  for (;;) {
    std::vector<uint8_t> message;
    parallel_->Broadcast(message);
    switch (CommandOf(message)) {
      case ParallelCommand::kStop:
        return updates;
      case ParallelCommand::kState:
        ImportState(DecodeState(message));
        break;
      case ParallelCommand::kChunks:
        for (auto& c : DecodeChunks(message)) experience.push_back(std::move(c));
        break;
      case ParallelCommand::kTrain:
        TrainOn(std::move(experience), std::chrono::steady_clock::now());
        experience.clear();
        ++updates;
        break;
    }
  }
}

namespace {

// The update's valid samples, and their mean value and advantage, into `st`.
void SetValidSampleStats(const Experience& x, TrainStats& st) {
  int64_t num_valid = 0;
  double vsum = 0.0, asum = 0.0;
  for (int64_t i = 0; i < x.rows; ++i) {
    if (!x.valids[size_t(i)]) continue;
    ++num_valid;
    vsum += x.value(i);
    asum += x.advantages[size_t(i)];
  }
  st.valid_samples = num_valid;
  st.value_mean = num_valid ? vsum / double(num_valid) : 0.0;
  st.advantage_mean = num_valid ? asum / double(num_valid) : 0.0;
}

// Why the first `trainable` weights cannot be kept (one non-finite or beyond
// model::kMaxAbsWeight: an exploding step), or "".
std::string ExplodedWeights(const std::vector<float>& w, int64_t trainable, double lr) {
  const auto bad_weight = [](float v) {
    return !std::isfinite(v) || std::fabs(v) > model::kMaxAbsWeight;
  };
  const auto bad = std::find_if(w.begin(), w.begin() + trainable, bad_weight);
  if (bad == w.begin() + trainable) return "";
  return fmt::format(
      "{} weight(s) non-finite or beyond +-{:g} after the update (weight {} = {}; learning rate "
      "{:g})",
      std::count_if(w.begin(), w.begin() + trainable, bad_weight), double(model::kMaxAbsWeight),
      bad - w.begin(), *bad, lr);
}

}  // namespace

PpoLearner::UpdateUndo PpoLearner::KeepForUndo() {
  return {model_.params(), adam_.m(), adam_.v(), adam_.step(), scheduler_, rng_};
}

void PpoLearner::Undo(const UpdateUndo& undo) {
  model_.params() = undo.params;
  adam_.m() = undo.adam_m;
  adam_.v() = undo.adam_v;
  adam_.set_step(undo.adam_step);
  scheduler_ = undo.scheduler;
  rng_ = undo.rng;
}

TrainStats PpoLearner::TrainOn(std::vector<rollout::TrajectoryChunk> taken,
                               std::chrono::steady_clock::time_point t_begin) {
  SRMT_CHECK(!taken.empty(), "an update without chunks");
  const rollout::ChunkShape shape = taken.front().shape;
  Experience x(std::move(taken), shape);
  BootstrapValues(model_, x, parallel() ? total_workers_ : 0);
  const RunningMeanStd normalizer_before = returns_normalizer_;
  compute_advantages_returns(x.advantages.data(), x.returns.data(), x.rewards.data(),
                             x.dones.data(), x.time_outs.data(), x.values.data(), x.valids.data(),
                             config_.advantages,
                             config_.normalize_returns ? &returns_normalizer_ : nullptr, x.K, x.T);

  TrainStats st;
  st.samples = x.rows;
  // Finite but extreme inputs (a hostile or broken actor) can overflow here; such an update
  // is refused as a whole and changes nothing.
  auto refuse = [&](std::string why) {
    returns_normalizer_ = normalizer_before;
    st.refused = true;
    if (!why.empty()) st.refusal = std::move(why);
    st.version = version_;
    st.lr = scheduler_.lr();
    st.seconds = SecondsSince(t_begin);
    return st;
  };
  if (std::string bad = FirstNonFiniteTarget(x); !bad.empty()) return refuse(std::move(bad));
  SetValidSampleStats(x, st);
  const int64_t num_valid = st.valid_samples;

  const int64_t B = config_.batch_size, N = x.N;
  BatchInputs in(B, x.O, x.H, x.L);
  MinibatchTargets mb(B, N);
  const int64_t trainable = model_.trainable_prefix();
  st.prepare_seconds = SecondsSince(t_begin);
  model::WorkerSlice<float> slice{first_worker_, local_workers_, total_workers_, {}};
  if (parallel()) {
    slice.ordered_sum = [this](const auto& sums, const std::function<void(bool)>& add_own) {
      parallel_->OrderedSum(sums, add_own);
    };
  }
  // Kept so that an update that leaves a weight non-finite or beyond model::kMaxAbsWeight (an
  // exploding step) is refused whole, as bad inputs are, and a stop undoes it.
  const UpdateUndo undo = KeepForUndo();
  scheduler_.BeginTrainingIteration();
  double kl_sum = 0.0;
  int64_t num_minibatches = 0;
  for (int64_t epoch = 0; epoch < config_.num_epochs; ++epoch) {
    const auto minibatches =
        make_minibatches(x.rows, B, config_.recurrence, config_.shuffle_minibatches, rng_);
    for (const auto& idx : minibatches) {
      if (stop_ != nullptr && stop_->load() && !parallel()) {
        Undo(undo);
        st.interrupted = true;
        return refuse("stopped during the update");
      }
      SRMT_CHECK_EQ(int64_t(idx.size()), B);
      GatherMinibatch(x, idx, in, mb);
      x.CompactSharedMemory(in);
      const PpoAdvantageNorm norm = ppo_advantage_norm(mb.advantages.data(), mb.valids.data(), B);
      RowOrderedLossSums parts;  // each chunk's sums, kept by its first row
      auto loss = [&](int64_t r0, int64_t n, const float* logits, const float* value,
                      float* d_logits, float* d_value) {
        std::fill_n(d_logits, n * N, 0.0f);
        std::fill_n(d_value, n, 0.0f);
        PpoLossSums part;
        ppo_loss_chunk_forward_backward(part, d_logits, d_value, logits, value,
                                        mb.actions.data() + r0, mb.log_probs.data() + r0,
                                        mb.logits.data() + r0 * N, mb.values.data() + r0,
                                        mb.advantages.data() + r0, mb.returns.data() + r0,
                                        mb.valids.data() + r0, norm, config_.loss, n, N);
        parts.Add(r0, part);
      };
      model_.ZeroGrads();
      if (parallel()) {
        model_.TrainStep(x.Batch(in, B), loss, config_.dropout, &rng_, config_.chunk_rows, &slice);
        st.loss = ppo_loss_stats(GatherLossSums(*parallel_, parts), norm, config_.loss);
      } else {
        model_.TrainStep(x.Batch(in, B), loss, config_.dropout, &rng_, config_.chunk_rows);
        st.loss = ppo_loss_stats(parts.Total(), norm, config_.loss);
      }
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
      adam.lr = masked_learning_rate(scheduler_.lr(), x.rows, x.rows - num_valid);
      adam_.Step(model_.params().data(), model_.grads().data(), trainable, adam);
      scheduler_.AfterMinibatch(st.loss.kl_divergence);
      kl_sum += st.loss.kl_divergence;
      ++num_minibatches;
    }
    scheduler_.AfterEpoch();
  }
  if (parallel()) CheckRanksAgree(*parallel_, model_.params(), version_);
  // Every step skipped: nothing changed, so no new version (and no new returns statistics).
  if (num_minibatches == 0) return refuse({});
  if (std::string why = ExplodedWeights(model_.params(), trainable, scheduler_.lr());
      !why.empty()) {
    Undo(undo);
    return refuse(std::move(why));
  }
  ++version_;
  st.version = version_;
  st.kl_mean = num_minibatches ? kl_sum / double(num_minibatches) : 0.0;
  st.lr = scheduler_.lr();
  st.seconds = SecondsSince(t_begin);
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

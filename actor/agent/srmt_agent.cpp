// Single-agent SRMT inference that reproduces the centralised batch.
#include "actor/agent/srmt_agent.hpp"

#include <algorithm>

#include "actor/action_sampling.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"

namespace srmt::actor {

namespace {

// Where agent `a` of `A` sits in the centralised Infer: the contiguous share of the worker
// that holds it (model.cpp's Share) as (first row, rows).
std::pair<int64_t, int64_t> CentralShare(int64_t A, int64_t a, int threads) {
  const int workers = int(std::max<int64_t>(1, std::min<int64_t>(threads, A)));
  for (int w = 0; w < workers; ++w) {
    const int64_t lo = A * w / workers, hi = A * (w + 1) / workers;
    if (a >= lo && a < hi) return {lo, hi - lo};
  }
  return {0, A};
}

}  // namespace

SrmtAgent::SrmtAgent(const model::ModelConfig& config, const std::vector<float>& params,
                     SrmtAgentOptions options)
    : model_(config), options_(options), memory_(1, 1, config.hidden_size, config.history_len) {
  SRMT_CHECK_EQ(params.size(), model_.params().size());
  SRMT_CHECK_GE(options_.agent_id, 0);
  SRMT_CHECK_GE(options_.central_threads, 1);
  model_.params() = params;
}

void SrmtAgent::BeginEpisode(uint64_t episode) {
  memory_.StartEpisode(0);
  rng_.Seed(env::DeriveSeed(env::DeriveSeed(options_.seed, episode), uint64_t(options_.agent_id)));
}

int SrmtAgent::Act(std::span<const float> obs, std::span<const float> shared_memory,
                   int num_agents) {
  const model::ModelConfig& m = model_.config();
  const int64_t H = m.hidden_size, L = m.history_len, N = m.num_actions;
  const int64_t O = int64_t(m.obs_channels) * m.obs_size * m.obs_size;
  SRMT_CHECK_EQ(int64_t(obs.size()), O);
  SRMT_CHECK_EQ(int64_t(shared_memory.size()), int64_t(num_agents) * H);
  SRMT_CHECK_LT(options_.agent_id, num_agents);
  int64_t rows = 1, pos = 0;
  if (options_.batching == AgentBatching::kCentralised) {
    const auto [lo, n] = CentralShare(num_agents, options_.agent_id, options_.central_threads);
    rows = n;
    pos = options_.agent_id - lo;
  }
  obs_.resize(size_t(rows * O));
  mem_.resize(size_t(rows * H));
  hist_.resize(size_t(rows * L * H));
  first_.resize(size_t(rows));
  group_.assign(size_t(rows), 0);
  for (int64_t r = 0; r < rows; ++r) {
    std::copy(obs.begin(), obs.end(), obs_.begin() + r * O);
    std::copy(memory_.memory().begin(), memory_.memory().end(), mem_.begin() + r * H);
    std::copy(memory_.history().begin(), memory_.history().end(), hist_.begin() + r * L * H);
    first_[size_t(r)] = memory_.first_step()[0];
  }
  logits_.resize(size_t(rows * N));
  values_.resize(size_t(rows));
  new_memory_.resize(size_t(rows * H));
  encoding_.resize(size_t(rows * H));
  model::StepBatch<float> b;
  b.rows = rows;
  b.obs = obs_.data();
  b.memory = mem_.data();
  b.history = hist_.data();
  b.first_step = first_.data();
  b.shared_memory = shared_memory.data();
  b.num_groups = 1;
  b.shared_size = num_agents;
  b.group = group_.data();
  // One worker: the rows are the centralised worker's share, chunked from its start as there.
  nn::SetNumThreads(1);
  model_.Infer(b, {logits_.data(), values_.data(), new_memory_.data(), encoding_.data()});
  const float* lg = logits_.data() + pos * N;
  const int action =
      options_.greedy ? GreedyAction(lg, int(N)).action : SampleAction(lg, int(N), rng_).action;
  memory_.Update(std::span<const float>(new_memory_.data() + pos * H, size_t(H)),
                 std::span<const float>(encoding_.data() + pos * H, size_t(H)));
  return action;
}

}  // namespace srmt::actor

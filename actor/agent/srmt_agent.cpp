// Single-agent SRMT inference that reproduces the centralised batch.
#include "actor/agent/srmt_agent.hpp"

#include <algorithm>
#include <cstring>
#include <random>

#include "common/nn/tensor.hpp"
#include "common/model/action_sampling.hpp"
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

constexpr int64_t kCompactRows = 16;

}  // namespace

bool SrmtAgent::CompactMatches(int64_t rows, int64_t num_agents) {
  for (const auto& [key, ok] : compact_ok_) {
    if (key.first == rows && key.second == num_agents) return ok;
  }
  const model::ModelConfig& m = model_.config();
  const int64_t H = m.hidden_size, L = m.history_len, N = m.num_actions;
  const int64_t O = int64_t(m.obs_channels) * m.obs_size * m.obs_size;
  std::mt19937 gen(uint32_t(rows * 131 + num_agents));
  std::normal_distribution<float> normal;
  auto random = [&](int64_t n) {
    std::vector<float> v(static_cast<size_t>(n));
    for (auto& x : v) x = normal(gen);
    return v;
  };
  const std::vector<float> obs = random(rows * O), mem = random(rows * H),
                           hist = random(rows * L * H), shared = random(num_agents * H);
  const std::vector<int32_t> group(size_t(std::max(rows, kCompactRows)), 0);
  struct Out {
    std::vector<float> logits, values, memory, encoding;
  };
  auto infer = [&](int64_t n, const float* o, const float* me, const float* hi,
                   const uint8_t* first) {
    Out out{std::vector<float>(size_t(n * N)), std::vector<float>(size_t(n)),
            std::vector<float>(size_t(n * H)), std::vector<float>(size_t(n * H))};
    model::StepBatch<float> b;
    b.rows = n;
    b.obs = o;
    b.memory = me;
    b.history = hi;
    b.first_step = first;
    b.shared_memory = shared.data();
    b.num_groups = 1;
    b.shared_size = num_agents;
    b.group = group.data();
    model_.Infer(b, {out.logits.data(), out.values.data(), out.memory.data(), out.encoding.data()});
    return out;
  };
  bool ok = true;
  for (uint8_t first_step : {uint8_t(0), uint8_t(1)}) {
    const std::vector<uint8_t> firsts(size_t(std::max(rows, kCompactRows)), first_step);
    const Out full = infer(rows, obs.data(), mem.data(), hist.data(), firsts.data());
    const int64_t whole = kCompactRows * (rows / kCompactRows);
    for (int64_t r : {int64_t(0), whole / 2, whole - 1}) {
      std::vector<float> o(size_t(kCompactRows * O)), me(size_t(kCompactRows * H)),
          hi(size_t(kCompactRows * L * H));
      for (int64_t c = 0; c < kCompactRows; ++c) {
        std::copy_n(obs.data() + r * O, O, o.data() + c * O);
        std::copy_n(mem.data() + r * H, H, me.data() + c * H);
        std::copy_n(hist.data() + r * L * H, L * H, hi.data() + c * L * H);
      }
      const Out compact = infer(kCompactRows, o.data(), me.data(), hi.data(), firsts.data());
      auto same = [](const std::vector<float>& a, const std::vector<float>& b, int64_t at,
                     int64_t n) {
        return std::memcmp(a.data() + at * n, b.data(), size_t(n) * sizeof(float)) == 0;
      };
      ok = ok && same(full.logits, compact.logits, r, N) &&
           same(full.values, compact.values, r, 1) && same(full.memory, compact.memory, r, H) &&
           same(full.encoding, compact.encoding, r, H);
    }
  }
  compact_ok_.push_back({{rows, num_agents}, ok});
  return ok;
}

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
  rng_.Seed(
      util::DeriveSeed(util::DeriveSeed(options_.seed, episode), uint64_t(options_.agent_id)));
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
    nn::SetNumThreads(1);
    if (n >= kCompactRows && pos < kCompactRows * (n / kCompactRows) &&
        CompactMatches(n, num_agents)) {
      rows = kCompactRows;  // copies of this row: the same bits (see the header)
      pos = 0;
    }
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
  const int action = options_.greedy ? model::GreedyAction(lg, int(N)).action
                                     : model::SampleAction(lg, int(N), rng_).action;
  memory_.Update(std::span<const float>(new_memory_.data() + pos * H, size_t(H)),
                 std::span<const float>(encoding_.data() + pos * H, size_t(H)));
  return action;
}

}  // namespace srmt::actor

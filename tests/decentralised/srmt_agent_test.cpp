// One agent's inference (SrmtAgent) against the centralised batch: bit-identical memories and
// actions step after step for any agent count and centralised thread count.
#include "actor/agent/srmt_agent.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "common/nn/tensor.hpp"

namespace srmt::actor {
namespace {

struct Case {
  int agents, threads;
};

class SrmtAgentExact : public ::testing::TestWithParam<Case> {};

TEST_P(SrmtAgentExact, MatchesCentralisedBatchBitForBit) {
  const auto [A, threads] = GetParam();
  const model::ModelConfig cfg = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> central(cfg);
  central.InitWeights(11);
  const int64_t H = cfg.hidden_size, O = int64_t(cfg.obs_channels) * cfg.obs_size * cfg.obs_size;
  model::AgentMemory memory(1, A, cfg.hidden_size, cfg.history_len);
  std::vector<SrmtAgent> agents;
  for (int a = 0; a < A; ++a) {
    agents.emplace_back(
        cfg, central.params(),
        SrmtAgentOptions{.agent_id = a, .greedy = true, .central_threads = threads});
    agents.back().BeginEpisode(0);
  }
  std::mt19937 gen(5);
  std::normal_distribution<float> normal;
  std::vector<float> obs(size_t(A * O)), logits(size_t(A) * 5), values(static_cast<size_t>(A)),
      new_memory(size_t(A * H)), encoding(size_t(A * H));
  for (int step = 0; step < 4; ++step) {
    for (auto& x : obs) x = normal(gen);
    const std::vector<float> shared(memory.memory().begin(), memory.memory().end());
    const model::StepBatch<float> b = memory.Batch(obs.data());
    nn::SetNumThreads(threads);
    central.Infer(b, {logits.data(), values.data(), new_memory.data(), encoding.data()});
    int differing = 0;
    for (int a = 0; a < A; ++a) {
      const int action =
          agents[size_t(a)].Act(std::span<const float>(obs.data() + a * O, size_t(O)), shared, A);
      const float* lg = logits.data() + a * 5;
      const int expected = int(std::max_element(lg, lg + 5) - lg);
      EXPECT_EQ(action, expected) << "agent " << a << " step " << step;
      if (std::memcmp(agents[size_t(a)].memory().data(), new_memory.data() + a * H,
                      size_t(H) * sizeof(float)) != 0) {
        ++differing;
      }
    }
    EXPECT_EQ(differing, 0) << "memories not bit-identical at step " << step;
    memory.Update(new_memory, encoding);
  }
  nn::SetNumThreads(1);
}

INSTANTIATE_TEST_SUITE_P(Counts, SrmtAgentExact,
                         ::testing::Values(Case{2, 1}, Case{3, 1}, Case{17, 1}, Case{64, 1},
                                           Case{2, 2}, Case{17, 2}, Case{64, 2}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "A" + std::to_string(info.param.agents) + "_threads" +
                                  std::to_string(info.param.threads);
                         });

// The reason for the batching: one row alone rounds differently from the same row in a batch.
TEST(SrmtAgentSingleRow, DiffersFromTheBatchOnlyByRounding) {
  const model::ModelConfig cfg = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> central(cfg);
  central.InitWeights(11);
  const int A = 16;
  const int64_t H = cfg.hidden_size, O = int64_t(cfg.obs_channels) * cfg.obs_size * cfg.obs_size;
  model::AgentMemory memory(1, A, cfg.hidden_size, cfg.history_len);
  std::vector<float> obs(size_t(A * O), 0.5f), logits(size_t(A) * 5),
      values(static_cast<size_t>(A)), new_memory(size_t(A * H)), encoding(size_t(A * H));
  const model::StepBatch<float> b = memory.Batch(obs.data());
  central.Infer(b, {logits.data(), values.data(), new_memory.data(), encoding.data()});
  SrmtAgent single(cfg, central.params(),
                   SrmtAgentOptions{.agent_id = 3, .batching = AgentBatching::kSingleRow});
  single.BeginEpisode(0);
  const std::vector<float> shared(memory.memory().begin(), memory.memory().end());
  single.Act(std::span<const float>(obs.data() + 3 * O, size_t(O)), shared, A);
  for (int64_t h = 0; h < H; ++h) {
    EXPECT_NEAR(single.memory()[size_t(h)], new_memory[size_t(3 * H + h)], 1e-4f);
  }
}

}  // namespace
}  // namespace srmt::actor

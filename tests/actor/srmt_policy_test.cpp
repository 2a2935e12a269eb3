// SrmtEpisodePolicy through the evaluation library: runs whole Bottleneck episodes,
// deterministic, and greedy actions are the argmax of the model's logits.
#include "actor/srmt_policy.hpp"

#include <gtest/gtest.h>

#include "env_server/eval/eval_sets.hpp"

namespace srmt::actor {
namespace {

TEST(SrmtEpisodePolicy, EvaluatesBottleneckEpisodesDeterministically) {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> init(m);
  init.InitWeights(2);
  auto params = std::make_shared<const std::vector<float>>(init.params());
  env::EnvConfig base;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  const auto instances = env::BottleneckInstances({3, 5}, 3, base);
  env::EvalOptions opt;
  opt.num_threads = 2;
  for (bool greedy : {true, false}) {
    const auto r1 = env::RunEvaluation(instances, SrmtPolicyFactory(m, params, greedy, 1), opt);
    const auto r2 = env::RunEvaluation(instances, SrmtPolicyFactory(m, params, greedy, 1), opt);
    ASSERT_EQ(r1.size(), instances.size());
    for (size_t i = 0; i < r1.size(); ++i) {
      EXPECT_TRUE(r1[i].metrics.final);
      EXPECT_EQ(r1[i].metrics.soc, r2[i].metrics.soc);
      EXPECT_EQ(r1[i].metrics.steps, r2[i].metrics.steps);
    }
  }
}

TEST(SrmtEpisodePolicy, GreedyActsOnTheArgmax) {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> model(m);
  model.InitWeights(3);
  const auto inst = env::BottleneckInstances({4}, 1)[0];
  env::EnvConfig cfg = inst.config;
  cfg.observation_type = env::ObservationType::kSrmt;
  env::Environment env(inst.grid, cfg);
  env::EnvBuffers buf(env.num_agents(), env.obs_radius());
  env.Reset(buf.view());
  SrmtEpisodePolicy policy(m, model.params(), /*greedy=*/true);
  policy.BeginEpisode(env, 0);
  std::vector<int32_t> actions(2);
  policy.Act(env, buf.view(), actions);
  // The first step: no memory token, so the same rows alone give the same logits.
  std::vector<float> zeros(2 * m.hidden_size * (1 + m.history_len), 0.0f);
  std::vector<uint8_t> first(2, 1);
  std::vector<int32_t> group(2, 0);
  model::StepBatch<float> b{2,
                            buf.observations.data(),
                            zeros.data(),
                            zeros.data(),
                            first.data(),
                            zeros.data(),
                            1,
                            2,
                            group.data()};
  std::vector<float> logits(10);
  model.Infer(b, {logits.data(), nullptr, nullptr, nullptr});
  for (int a = 0; a < 2; ++a) {
    int best = 0;
    for (int n = 1; n < 5; ++n)
      if (logits[a * 5 + n] > logits[a * 5 + best]) best = n;
    EXPECT_EQ(actions[a], best);
  }
}

}  // namespace
}  // namespace srmt::actor

// SrmtEpisodePolicy through the evaluation library: runs whole Bottleneck episodes,
// deterministic, and greedy actions are the argmax of the model's logits.
#include "actor/srmt_policy.hpp"

#include <gtest/gtest.h>

#include "env_server/eval/eval_sets.hpp"
#include "env_server/map/random_map.hpp"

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

// Fresh bottleneck-preset weights and the first step of an L=4 Bottleneck episode.
struct FirstStep {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> model{m};
  env::EvalInstance inst = env::BottleneckInstances({4}, 1)[0];
  env::Environment env{inst.grid, SrmtObservation(inst.config)};
  env::EnvBuffers buf{env.num_agents(), env.obs_radius()};

  FirstStep() {
    model.InitWeights(3);
    env.Reset(buf.view());
  }
  static env::EnvConfig SrmtObservation(env::EnvConfig c) {
    c.observation_type = env::ObservationType::kSrmt;
    return c;
  }
  // The policy's actions at the first step.
  std::vector<int32_t> Actions(bool greedy, uint64_t seed = 0, float temperature = 1.0f) {
    SrmtEpisodePolicy policy(m, model.params(), greedy, seed, temperature);
    policy.BeginEpisode(env, 0);
    std::vector<int32_t> actions(size_t(env.num_agents()));
    policy.Act(env, buf.view(), actions);
    return actions;
  }
};

TEST(SrmtEpisodePolicy, GreedyActsOnTheArgmax) {
  FirstStep f;
  const model::ModelConfig& m = f.m;
  env::EnvBuffers& buf = f.buf;
  const std::vector<int32_t> actions = f.Actions(/*greedy=*/true);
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
  f.model.Infer(b, {logits.data(), nullptr, nullptr, nullptr});
  for (int a = 0; a < 2; ++a) {
    int best = 0;
    for (int n = 1; n < 5; ++n)
      if (logits[a * 5 + n] > logits[a * 5 + best]) best = n;
    EXPECT_EQ(actions[a], best);
  }
}

// Sampling at a temperature: T -> 0 samples the argmax; T = 1 samples the policy as trained
// (near-uniform logits of fresh weights: other actions too); the same seed, the same draws.
TEST(SrmtEpisodePolicy, TemperatureSharpensSampling) {
  FirstStep f;
  const std::vector<int32_t> argmax = f.Actions(true);
  int cold_matches = 0, warm_matches = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    cold_matches += f.Actions(false, seed, 0.01f) == argmax;
    warm_matches += f.Actions(false, seed, 1.0f) == argmax;
    EXPECT_EQ(f.Actions(false, seed, 0.7f), f.Actions(false, seed, 0.7f));
  }
  EXPECT_EQ(cold_matches, 100);
  EXPECT_LT(warm_matches, 75);
}

// The CS-PIBT shield on a dense lifelong map with untrained weights: the environment carries
// out every shielded move (no collisions to refuse), while the bare policy has moves refused.
TEST(SrmtEpisodePolicy, ShieldedActionsAreNeverRefused) {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  model::SrmtModel<float> init(m);
  init.InitWeights(4);
  const env::Grid grid = env::GenerateRandomMap({12, 12, 0.25}, 11);
  env::EnvConfig config;
  config.num_agents = 40;
  config.obs_radius = m.obs_size / 2;
  config.observation_type = env::ObservationType::kSrmt;
  config.on_target = env::OnTarget::kRestart;
  config.max_episode_steps = 40;
  config.seed = 6;
  auto refused = [&](bool shield) {
    env::Environment env(grid, config);
    env::EnvBuffers buf(env.num_agents(), env.obs_radius());
    env.Reset(buf.view());
    SrmtEpisodePolicy policy(m, init.params(), /*greedy=*/false, 1, 1.0f, shield);
    policy.BeginEpisode(env, 0);
    std::vector<int32_t> actions(size_t(env.num_agents()));
    int64_t n = 0;
    for (int t = 0; t < 40 && !env.done(); ++t) {
      const auto before = env.positions();
      policy.Act(env, buf.view(), actions);
      env.Step(actions, buf.view());
      for (int i = 0; i < env.num_agents(); ++i)
        n += env.position(i) != env::Move(before[size_t(i)], actions[size_t(i)]);
    }
    return n;
  };
  EXPECT_GT(refused(false), 0);
  EXPECT_EQ(refused(true), 0);
}

}  // namespace
}  // namespace srmt::actor

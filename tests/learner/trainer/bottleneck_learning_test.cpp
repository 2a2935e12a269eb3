// Learning on Bottleneck: a short in-process run (corridors 3..8, directional reward, srmt
// core, fixed seeds) must give a policy whose evaluation (sampled actions, as it acts in
// training) reaches CSR >= 0.9; the greedy evaluation is printed beside it.
#include <gtest/gtest.h>

#include <iostream>

#include "actor/srmt_policy.hpp"
#include "common/config/loader.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "learner/trainer/cli/local_training.hpp"

namespace srmt::learner {
namespace {

TEST(BottleneckLearning, ShortCorridorsReachCsr90) {
  LocalTrainingOptions opt;
  opt.config =
      config::LoadConfigFile(std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml",
                             {"env.bottleneck_min_length=3", "env.bottleneck_max_length=8",
                              "sampling.batch_size=2048", "sampling.num_batches_per_epoch=4",
                              "sampling.num_workers=2", "sampling.num_envs_per_worker=32",
                              "sampling.shuffle_minibatches=true", "experiment.seed=1"});
  // A step budget (not time) so a loaded machine trains as far; the time limit is a guard.
  // No early stop: the training CSR is over finished episodes, which favours the short
  // successful ones, so the whole budget is spent.
  opt.max_env_steps = 1'200'000;
  opt.max_seconds = 600;
  opt.csr_window = 1000;
  opt.progress = &std::cout;
  const LocalTrainingResult r = RunLocalTraining(opt);
  PrintThroughputSplit(std::cout, r);
  ASSERT_FALSE(r.curve.empty());
  std::cout << "learning curve (agent-steps, seconds, training CSR, ISR over the last "
            << opt.csr_window << " episodes):\n";
  for (size_t i = 0; i < r.curve.size(); i += 5) {
    const CurvePoint& p = r.curve[i];
    std::cout << "  " << p.agent_steps << " " << p.seconds << " " << p.csr << " " << p.isr << "\n";
  }

  env::EnvConfig base;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  const auto instances = env::BottleneckInstances({3, 4, 5, 6, 7, 8}, 20, base);
  env::EvalOptions eval;
  eval.num_threads = 2;
  auto params = std::make_shared<const std::vector<float>>(r.params);
  double csr_of[2] = {0.0, 0.0};
  for (bool greedy : {false, true}) {
    const auto episodes = env::RunEvaluation(
        instances, actor::SrmtPolicyFactory(r.model, params, greedy, /*seed=*/7), eval);
    env::PrintTable(std::cout, env::Summarize(instances, episodes));
    for (const auto& e : episodes) csr_of[greedy] += e.metrics.csr;
    csr_of[greedy] /= double(episodes.size());
    std::cout << "evaluation CSR (" << (greedy ? "greedy" : "sampled")
              << " actions, L=3..8, 20 seeds each): " << csr_of[greedy] << "\n";
  }
  const double csr = csr_of[0];
  EXPECT_GE(csr, 0.9);
}

}  // namespace
}  // namespace srmt::learner

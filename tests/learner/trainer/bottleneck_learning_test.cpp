// Learning on Bottleneck: a short in-process run (corridors 3..8, directional reward, srmt
// core, fixed seeds) must give a policy whose evaluation (sampled actions, as it acts in
// training) reaches CSR >= 0.9; the greedy evaluation is printed beside it. The same run with
// the encoder's Winograd products in bf16 (model.compute=bf16, same seeds) must learn as well:
// CSR >= 0.9 too, and not below fp32's by more than the 95% confidence interval of the
// difference of the two means.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "actor/srmt_policy.hpp"
#include "common/config/loader.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "learner/trainer/cli/local_training.hpp"

namespace srmt::learner {
namespace {

struct Evaluated {
  double mean = 0, se = 0;  // sampled-action CSR over the evaluation episodes, its standard error
};

Evaluated TrainAndEvaluate(const std::string& compute) {
  std::cout << "== model.compute=" << compute << "\n";
  LocalTrainingOptions opt;
  opt.config = config::LoadConfigFile(
      std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml",
      {"env.bottleneck_min_length=3", "env.bottleneck_max_length=8", "sampling.batch_size=2048",
       "sampling.num_batches_per_epoch=4", "sampling.num_workers=2",
       "sampling.num_envs_per_worker=32", "sampling.shuffle_minibatches=true", "experiment.seed=1",
       "model.compute=" + compute});
  // A step budget (not time) so a loaded machine trains as far; the time limit is a guard.
  // No early stop: the training CSR is over finished episodes, which favours the short
  // successful ones, so the whole budget is spent.
  opt.max_env_steps = 1'200'000;
  opt.max_seconds = 600;
  opt.csr_window = 1000;
  opt.progress = &std::cout;
  const LocalTrainingResult r = RunLocalTraining(opt);
  PrintThroughputSplit(std::cout, r);
  EXPECT_FALSE(r.curve.empty());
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
  Evaluated sampled;
  for (bool greedy : {false, true}) {
    const auto episodes = env::RunEvaluation(
        instances, actor::SrmtPolicyFactory(r.model, params, greedy, /*seed=*/7), eval);
    env::PrintTable(std::cout, env::Summarize(instances, episodes));
    double s = 0, s2 = 0;
    for (const auto& e : episodes) {
      s += e.metrics.csr;
      s2 += e.metrics.csr * e.metrics.csr;
    }
    const double n = double(episodes.size()), mean = s / n;
    const double se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / std::max(1.0, n - 1));
    std::cout << "evaluation CSR (" << (greedy ? "greedy" : "sampled")
              << " actions, L=3..8, 20 seeds each): " << mean << " +- " << 1.96 * se << "\n";
    if (!greedy) sampled = {mean, se};
  }
  return sampled;
}

TEST(BottleneckLearning, ShortCorridorsReachCsr90InFp32AndBf16) {
  const Evaluated fp32 = TrainAndEvaluate("fp32");
  EXPECT_GE(fp32.mean, 0.9);
  const Evaluated bf16 = TrainAndEvaluate("bf16");
  EXPECT_GE(bf16.mean, 0.9);
  const double ci = 1.96 * std::hypot(fp32.se, bf16.se);
  std::cout << "sampled CSR: fp32 " << fp32.mean << ", bf16 " << bf16.mean << ", difference "
            << bf16.mean - fp32.mean << " (95% CI +- " << ci << ")\n";
  EXPECT_GE(bf16.mean, fp32.mean - ci) << "bf16 learns worse than fp32 beyond the CI";
}

}  // namespace
}  // namespace srmt::learner

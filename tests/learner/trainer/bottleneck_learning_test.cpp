// Learning on Bottleneck: a short in-process run (corridors 3..8, directional reward, srmt
// core, fixed seeds) must give a policy whose evaluation (sampled actions, as it acts in
// training) reaches CSR >= 0.9; the greedy evaluation is printed beside it.
// Bf16Learning (label slow): the same run on seeds 1..10 (SRMT_BF16_SEEDS overrides) with the
// encoder's Winograd products in fp32 and in bf16 (model.compute); bf16's mean CSR over the
// seeds must not be below fp32's by more than the 95% confidence interval of the difference
// (t, 2n - 2 degrees of freedom). Few seeds say little: this short run either finds the
// corridor's rule within its budget or does not (CSR near 1 or near 0), for either
// arithmetic (fp32 gave 0 on seeds 4 and 8, bf16 0.108 on seed 2), and any change of
// rounding anywhere in the model moves which seeds find it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "actor/local_actors.hpp"
#include "actor/srmt_policy.hpp"
#include "common/config/loader.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/stats.hpp"
#include "learner/trainer/local_training.hpp"

namespace srmt::learner {
namespace {

struct Evaluated {
  double mean = 0, se = 0;  // sampled-action CSR over the evaluation episodes, its standard error
};

Evaluated TrainAndEvaluate(const std::string& compute, int seed) {
  std::cout << "== model.compute=" << compute << " experiment.seed=" << seed << "\n";
  LocalTrainingOptions opt;
  opt.config = config::LoadConfigFile(
      std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml",
      {"env.bottleneck_min_length=3", "env.bottleneck_max_length=8", "sampling.batch_size=2048",
       "sampling.num_batches_per_epoch=4", "sampling.num_workers=2",
       "sampling.num_envs_per_worker=32", "sampling.shuffle_minibatches=true",
       "experiment.seed=" + std::to_string(seed), "model.compute=" + compute});
  // A step budget (not time) so a loaded machine trains as far; the time limit is a guard.
  // No early stop: the training CSR is over finished episodes, which favours the short
  // successful ones, so the whole budget is spent.
  opt.max_env_steps = 1'200'000;
  opt.max_seconds = 600;
  opt.csr_window = 1000;
  opt.progress = &std::cout;
  opt.make_actors = actor::LocalActorsFor(opt.config);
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

TEST(BottleneckLearning, ShortCorridorsReachCsr90) {
  EXPECT_GE(TrainAndEvaluate("fp32", 1).mean, 0.9);
}

// Seeds from SRMT_BF16_SEEDS (1..10 when unset); anything but two or more integers fails.
std::vector<int> Bf16Seeds() {
  const char* env = std::getenv("SRMT_BF16_SEEDS");
  if (!env) return {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  std::istringstream in(env);
  std::vector<int> seeds;
  for (int s; in >> s;) seeds.push_back(s);
  if (!in.eof() || seeds.size() < 2) {
    ADD_FAILURE() << "SRMT_BF16_SEEDS=\"" << env << "\": want two or more integer seeds";
    return {};
  }
  return seeds;
}

TEST(Bf16Learning, BottleneckLearnsAsWellAsFp32) {
  double sum[2] = {0, 0}, sum2[2] = {0, 0};
  const std::vector<int> seeds = Bf16Seeds();
  if (seeds.empty()) return;
  for (int seed : seeds)
    for (int bf16 = 0; bf16 < 2; ++bf16) {
      const double csr = TrainAndEvaluate(bf16 ? "bf16" : "fp32", seed).mean;
      sum[bf16] += csr;
      sum2[bf16] += csr * csr;
      std::cout << "seed " << seed << (bf16 ? " bf16" : " fp32") << ": sampled CSR " << csr << "\n";
    }
  const double n = double(seeds.size()), m32 = sum[0] / n, m16 = sum[1] / n;
  const double v32 = std::max(0.0, (sum2[0] - n * m32 * m32) / (n - 1));
  const double v16 = std::max(0.0, (sum2[1] - n * m16 * m16) / (n - 1));
  const double ci = env::StudentT95(2 * int(seeds.size()) - 2) * std::sqrt(v32 / n + v16 / n);
  std::cout << "mean sampled CSR over " << seeds.size() << " seeds: fp32 " << m32 << ", bf16 "
            << m16 << ", difference " << m16 - m32 << " (95% CI +- " << ci << ")\n";
  EXPECT_GE(m16, m32 - ci) << "bf16 learns worse than fp32 beyond the CI";
}

}  // namespace
}  // namespace srmt::learner

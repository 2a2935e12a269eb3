// Learning on Bottleneck: the default run (deploy/configs/bottleneck-short.yaml: corridors
// 3..8, directional reward, srmt core, 1.6M agent-steps) in one process, then its policy
// evaluated with sampled actions (as it acts in training) on each training length, 20 seeds
// each; "solved" is CSR >= 0.95 at every length.
// - BottleneckLearning (label learning): seed 1 solves it; the greedy evaluation is printed.
// - SeedsLearning (labels learning, slow): seeds 1..10 (SRMT_LEARNING_SEEDS overrides), in
//   the arithmetic SRMT_LEARNING_COMPUTE names (fp32 unless set; bf16), solve it on at least
//   9 of 10 (90% of the seeds, rounded up), printed as k of n with the Wilson interval.
// - Bf16Learning (labels learning, slow): the same seeds (SRMT_BF16_SEEDS) in fp32 and in
//   bf16; bf16's mean CSR must not be below fp32's by more than the 95% confidence interval of
//   the difference (t, 2n - 2 degrees of freedom).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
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

constexpr double kSolvedCsr = 0.95;

struct Evaluated {
  double mean = 0, se = 0;  // sampled-action CSR over the evaluation episodes, its standard error
  double worst = 0;         // the lowest CSR of a training length
  bool solved() const { return worst >= kSolvedCsr; }
};

Evaluated TrainAndEvaluate(const std::string& compute, int seed) {
  std::cout << "== model.compute=" << compute << " experiment.seed=" << seed << "\n";
  LocalTrainingOptions opt;
  opt.config = config::LoadConfigFile(
      std::string(SRMT_CONFIG_DIR) + "/bottleneck-short.yaml",
      {"experiment.seed=" + std::to_string(seed), "model.compute=" + compute});
  // A step budget (not time) so a loaded machine trains as far; the time limit is a guard.
  // No early stop: the training CSR is over finished episodes, which favours the short
  // successful ones, so the whole budget is spent.
  opt.max_env_steps = opt.config.experiment.train_for_env_steps;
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
    const auto groups = env::Summarize(instances, episodes);
    env::PrintTable(std::cout, groups);
    double worst = 1.0;
    for (const auto& g : groups) worst = std::min(worst, g.csr.mean);
    double s = 0, s2 = 0;
    for (const auto& e : episodes) {
      s += e.metrics.csr;
      s2 += e.metrics.csr * e.metrics.csr;
    }
    const double n = double(episodes.size()), mean = s / n;
    const double se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / std::max(1.0, n - 1));
    std::cout << "evaluation CSR (" << (greedy ? "greedy" : "sampled")
              << " actions, L=3..8, 20 seeds each): " << mean << " +- " << 1.96 * se << "\n";
    if (!greedy) sampled = {mean, se, worst};
  }
  std::cout << "lowest CSR of a length (sampled): " << sampled.worst
            << (sampled.solved() ? " (solved)" : " (not solved)") << "\n";
  return sampled;
}

TEST(BottleneckLearning, DefaultRunSolvesTheTrainingLengths) {
  EXPECT_TRUE(TrainAndEvaluate("fp32", 1).solved());
}

// Seeds from the variable `name` (1..10 when unset); anything but two or more integers fails.
std::vector<int> SeedsFrom(const char* name) {
  const char* env = std::getenv(name);
  if (!env) return {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  std::istringstream in(env);
  std::vector<int> seeds;
  for (int s; in >> s;) seeds.push_back(s);
  if (!in.eof() || seeds.size() < 2) {
    ADD_FAILURE() << name << "=\"" << env << "\": want two or more integer seeds";
    return {};
  }
  return seeds;
}

TEST(SeedsLearning, DefaultRunSolvesNineOfTenSeeds) {
  const std::vector<int> seeds = SeedsFrom("SRMT_LEARNING_SEEDS");
  if (seeds.empty()) return;
  const char* compute_env = std::getenv("SRMT_LEARNING_COMPUTE");
  const std::string compute = compute_env ? compute_env : "fp32";
  std::vector<double> worst;
  for (int seed : seeds) {
    worst.push_back(TrainAndEvaluate(compute, seed).worst);
    std::cout << "seed " << seed << " " << compute << ": lowest CSR of a length " << worst.back()
              << "\n";
  }
  const env::SuccessCount c = env::CountSuccesses(worst, kSolvedCsr);
  const int need = (9 * c.n + 9) / 10;
  std::cout << "solved (CSR >= " << kSolvedCsr << " at every length 3..8, " << compute
            << "): " << c.k << " of " << c.n << " seeds, 95% Wilson interval [" << c.ci.lo << ", "
            << c.ci.hi << "]\n";
  // One Markdown row (docs/results/bottleneck-short/seeds.md holds the committed ones):
  // arithmetic and build, k of n with the Wilson interval, the lowest CSR of a length per seed.
#ifdef __AVX512F__
  const std::string build = compute + ", AVX-512 build";
#else
  const std::string build = compute + ", build without AVX-512";
#endif
  std::ostringstream row;
  row << "| " << build << " | " << c.k << " of " << c.n << " [" << std::fixed
      << std::setprecision(2) << c.ci.lo << ", " << c.ci.hi << "] |" << std::setprecision(3);
  for (double w : worst) row << " " << w << " |";
  std::cout << "row: " << row.str() << "\n";
  if (const char* out = std::getenv("SRMT_LEARNING_OUT")) {
    std::ofstream f(out, std::ios::app);
    f << row.str() << "\n";
    EXPECT_TRUE(f.good()) << "SRMT_LEARNING_OUT=" << out << ": cannot append";
  }
  EXPECT_GE(c.k, need) << "the default run solved " << c.k << " of " << c.n << " seeds";
}

TEST(Bf16Learning, BottleneckLearnsAsWellAsFp32) {
  double sum[2] = {0, 0}, sum2[2] = {0, 0};
  const std::vector<int> seeds = SeedsFrom("SRMT_BF16_SEEDS");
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

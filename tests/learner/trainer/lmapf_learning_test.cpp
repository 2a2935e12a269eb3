// Learning on lifelong MAPF: behaviour cloning of PIBT then a short PPO run from those weights,
// on three training mazes with 16 agents (a few minutes on 2 cores), must give a policy whose
// throughput on held-out seeds beats the shortest-path baseline's on the same episodes.
// Bf16Learning (label slow): the same with the encoder's Winograd products in bf16
// (model.compute=bf16, same seeds) must beat the baseline too and not fall below fp32's
// throughput by more than the 95% confidence interval of the paired difference over the
// held-out episodes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "actor/local_actors.hpp"
#include "actor/srmt_policy.hpp"
#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/model/checkpoint.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/eval/stats.hpp"
#include "learner/trainer/behaviour_cloning.hpp"
#include "learner/trainer/learner_loop.hpp"
#include "learner/trainer/local_training.hpp"

namespace srmt::learner {
namespace {

double MeanThroughput(std::span<const env::EpisodeResult> episodes) {
  double s = 0.0;
  for (const auto& e : episodes) s += e.metrics.avg_throughput;
  return s / double(episodes.size());
}

double MeanThroughput(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / double(v.size());
}

// Per-episode throughput of the cloned-and-tuned policy and of shortest-path on the held-out
// episodes.
struct Evaluated {
  std::vector<double> ours, baseline;
};

Evaluated TrainAndEvaluate(const std::string& compute) {
  std::cout << "== model.compute=" << compute << "\n";
  const std::vector<std::string> overrides = {"env.map_name_pattern=mazes-s[0-2]_.*",
                                              "env.num_agents=16",
                                              "env.max_episode_steps=128",
                                              "sampling.batch_size=2048",
                                              "sampling.num_batches_per_epoch=2",
                                              "experiment.seed=3",
                                              "model.compute=" + compute};
  const config::Config cfg =
      config::LoadConfigFile(std::string(SRMT_CONFIG_DIR) + "/lifelong-mazes-lite.yaml", overrides);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("srmt_lmapf_learning_" + std::to_string(::getpid()) + "_" + compute);
  std::filesystem::create_directories(dir);

  BehaviourCloningOptions bc;
  bc.config = cfg;
  bc.expert = "pibt";
  bc.max_env_steps = 400'000;  // a step budget, so a loaded machine trains as far
  bc.out = (dir / "bc.safetensors").string();
  bc.progress = &std::cout;
  bc.progress_every_s = 20;
  const BehaviourCloningResult cloned = RunBehaviourCloning(bc);
  std::cout << "bc: " << cloned.samples << " samples, expert actions matched " << cloned.accuracy
            << ", expert throughput " << cloned.expert_throughput << "\n";
  EXPECT_GT(cloned.accuracy, 0.6);

  LocalTrainingOptions ppo;
  ppo.config = cfg;
  ppo.max_env_steps = 200'000;
  ppo.max_seconds = 600;
  ppo.init_weights = bc.out;
  ppo.run_dir = (dir / "ppo").string();
  ppo.progress = &std::cout;
  ppo.make_actors = actor::LocalActorsFor(ppo.config);
  const LocalTrainingResult tuned = RunLocalTraining(ppo);

  // Held-out episodes: the same mazes, seeds the training never drew.
  const auto source = env::EpisodeSourceFrom(cfg.env);
  const std::vector<env::EvalInstance> instances =
      env::EpisodeInstances(*source, 1'000'000, 24, int(cfg.env.obs_radius));
  env::EvalOptions eval;
  eval.num_threads = 2;
  const model::ModelConfig mc = config::ModelConfigFrom(cfg);
  const auto srmt = env::RunEvaluation(
      instances,
      actor::SrmtPolicyFactory(mc, std::make_shared<const std::vector<float>>(tuned.params),
                               /*greedy=*/false, 7),
      eval);
  const auto shortest =
      env::RunEvaluation(instances, env::BaselinePolicyFactory("shortest-path"), eval);
  const double ours = MeanThroughput(srmt), baseline = MeanThroughput(shortest);
  std::cout << "held-out throughput (" << compute << "): SRMT (BC + PPO) " << ours
            << ", shortest-path " << baseline << "\n";
  EXPECT_GT(ours, baseline * 1.5);
  std::filesystem::remove_all(dir);
  Evaluated e;
  for (const auto& x : srmt) e.ours.push_back(x.metrics.avg_throughput);
  for (const auto& x : shortest) e.baseline.push_back(x.metrics.avg_throughput);
  return e;
}

TEST(LmapfLearning, ClonedAndTunedPolicyBeatsShortestPath) { TrainAndEvaluate("fp32"); }

TEST(Bf16Learning, LmapfLearnsAsWellAsFp32) {
  const Evaluated fp32 = TrainAndEvaluate("fp32");
  const Evaluated bf16 = TrainAndEvaluate("bf16");
  ASSERT_EQ(fp32.ours.size(), bf16.ours.size());
  // The same held-out episodes: the paired differences' mean and its 95% CI (t, n - 1 df).
  std::vector<double> diff;
  for (size_t i = 0; i < fp32.ours.size(); ++i) diff.push_back(bf16.ours[i] - fp32.ours[i]);
  const env::MeanCi d = env::MeanWithCi(diff);
  const double mean = d.mean, ci = d.ci95;
  std::cout << "held-out throughput bf16 - fp32: " << mean << " (95% CI +- " << ci << "), fp32 "
            << MeanThroughput(fp32.ours) << ", bf16 " << MeanThroughput(bf16.ours) << "\n";
  EXPECT_GE(mean, -ci) << "bf16 learns worse than fp32 beyond the CI";
}

}  // namespace
}  // namespace srmt::learner

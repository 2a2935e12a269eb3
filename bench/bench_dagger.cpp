// DAgger against plain cloning on lifelong MAPF, measured: the same expert (PIBT), the same
// budget of labelled agent-steps, the same seed, on three training mazes with 16 agents; both
// cloned policies (no PPO) are evaluated on 24 held-out episodes (seeds the training never
// drew), and the paired difference of their throughput is printed with its 95% interval.
//
//   bench_dagger --steps 400000 --ramp 0.5
//
// Plain cloning sees only the states the expert visits; DAgger (Ross, Gordon and Bagnell,
// AISTATS 2011) labels the states the policy reaches itself. Results: docs/training.md.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "actor/srmt_policy.hpp"
#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/model/checkpoint.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/eval/stats.hpp"
#include "learner/trainer/behaviour_cloning.hpp"

namespace srmt::learner {
namespace {
config::Config Config() {
  return config::LoadConfigFile(std::string(SRMT_CONFIG_DIR) + "/lifelong-mazes-lite.yaml",
                                {"env.map_name_pattern=mazes-s[0-2]_.*", "env.num_agents=16",
                                 "env.max_episode_steps=128", "experiment.seed=3"});
}

// Cloned weights of `expert` after `steps` labelled agent-steps, plain or DAgger.
std::vector<float> Clone(const config::Config& cfg, bool dagger, int64_t steps, double ramp,
                         const std::filesystem::path& out) {
  BehaviourCloningOptions bc;
  bc.dagger_ramp = ramp;
  bc.config = cfg;
  bc.expert = "pibt";
  bc.max_env_steps = steps;
  bc.dagger = dagger;
  bc.out = out.string();
  bc.progress = &std::cout;
  bc.progress_every_s = 30;
  const BehaviourCloningResult r = RunBehaviourCloning(bc);
  std::cout << (dagger ? "DAgger" : "plain cloning") << ": " << r.samples
            << " agent-steps, expert actions matched " << r.accuracy << ", policy acted "
            << r.policy_share << " of the steps\n";
  return model::LoadCheckpoint<float>(bc.out).params();
}

// Per-episode throughput of `params` on 24 held-out episodes (seeds the training never drew).
std::vector<double> HeldOutThroughput(const config::Config& cfg, const std::vector<float>& params) {
  const auto source = env::EpisodeSourceFrom(cfg.env);
  const std::vector<env::EvalInstance> instances =
      env::EpisodeInstances(*source, 2'000'000, 24, int(cfg.env.obs_radius));
  env::EvalOptions eval;
  eval.num_threads = 2;
  const auto results = env::RunEvaluation(
      instances,
      actor::SrmtPolicyFactory(config::ModelConfigFrom(cfg),
                               std::make_shared<const std::vector<float>>(params),
                               /*greedy=*/false, 7),
      eval);
  std::vector<double> throughput;
  for (const auto& r : results) throughput.push_back(r.metrics.avg_throughput);
  return throughput;
}

int Run(int64_t steps, double ramp) {
  const config::Config cfg = Config();
  const auto dir =
      std::filesystem::temp_directory_path() / ("srmt_bench_dagger_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::vector<double> plain =
      HeldOutThroughput(cfg, Clone(cfg, false, steps, ramp, dir / "bc.safetensors"));
  const std::vector<double> dagger =
      HeldOutThroughput(cfg, Clone(cfg, true, steps, ramp, dir / "dagger.safetensors"));
  std::filesystem::remove_all(dir);
  const env::MeanCi d = env::PairedDifference(dagger, plain);
  fmt::print(
      "{} labelled agent-steps, dagger ramp {}: held-out throughput DAgger {:.4f}, plain cloning "
      "{:.4f}; DAgger - plain {:+.4f} +- {:.4f} (95%, {} paired episodes)\n",
      steps, ramp, env::MeanWithCi(dagger).mean, env::MeanWithCi(plain).mean, d.mean, d.ci95, d.n);
  return 0;
}

}  // namespace
}  // namespace srmt::learner

int main(int argc, char** argv) {
  CLI::App app{"bench_dagger: DAgger against plain cloning of PIBT, the same budget"};
  int64_t steps = 400'000;
  double ramp = 0.5;
  app.add_option("--steps", steps, "labelled agent-steps of each")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--ramp", ramp, "DAgger's ramp (BehaviourCloningOptions::dagger_ramp)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return srmt::learner::Run(steps, ramp);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_dagger: error: {}\n", e.what());
    return 1;
  }
}

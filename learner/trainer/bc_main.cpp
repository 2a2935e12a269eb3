// srmt_bc: behaviour cloning of a planner into the SRMT policy of an experiment config, the warm
// start of `srmt_train --init-weights`.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "common/config/cli_flags.hpp"
#include "common/config/loader.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"
#include "env_server/env/policies.hpp"
#include "learner/trainer/behaviour_cloning.hpp"

int main(int argc, char** argv) {
  CLI::App app{"srmt_bc: behaviour cloning of a planner (PIBT, Follower's planner) into SRMT"};
  srmt::util::StandardCommandLine(app);
  srmt::learner::BehaviourCloningOptions o;
  srmt::config::ConfigFlags config_flags;
  int threads = 0;
  srmt::config::AddConfigFlags(app, config_flags)->required();
  app.add_option("--expert", o.expert, "the planner to imitate")
      ->check(CLI::IsMember(srmt::env::BaselinePolicyNames()))
      ->capture_default_str();
  app.add_option("--max-env-steps", o.max_env_steps, "agent-steps of expert experience")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-seconds", o.max_seconds, "time budget (0: none)")
      ->check(srmt::util::kNonNegativeFinite);
  app.add_option("--envs", o.num_envs, "environments stepped together")
      ->check(srmt::util::CountUpTo(65536))
      ->capture_default_str();
  app.add_option("--rollout", o.rollout, "steps collected per update")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--epochs", o.epochs, "gradient steps per collection")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--lr", o.learning_rate, "Adam learning rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI::Option* dagger =
      app.add_flag("--dagger", o.dagger,
                   "DAgger: the states from a mix of the expert and the policy, labelled by the "
                   "expert (plain cloning without it)");
  app.add_option("--dagger-ramp", o.dagger_ramp,
                 "with --dagger: the share of --max-env-steps over which the expert's share of "
                 "the steps falls from 1 to 0")
      ->check(CLI::Range(0.0, 1.0))
      ->needs(dagger)
      ->capture_default_str();
  app.add_option("--threads", threads, "threads of the model's kernels (default: as built)");
  app.add_option("--out", o.out, "the cloned weights (safetensors)")->required();
  app.add_option("--init-weights", o.init_weights, "start from these weights (same model)")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  try {
    srmt::nn::TuneAllocator();
    o.config = srmt::config::LoadConfig(config_flags);
    o.progress = &std::cout;
    // SIGINT/SIGTERM end the run like a budget (what was trained so far is written).
    o.stop = &srmt::util::InstallStopSignals();
    if (threads > 0) srmt::nn::SetNumThreads(threads);
    const auto r = srmt::learner::RunBehaviourCloning(o);
    fmt::print(
        "cloned {} on {} agent-steps in {:.0f} s ({} updates): last cross-entropy {:.3f}, "
        "expert actions matched {:.3f}; {} throughput {:.3f}{}\nwrote {}\n",
        o.expert, r.samples, r.seconds, r.updates, r.loss, r.accuracy,
        o.dagger ? "collection" : "expert", r.expert_throughput,
        o.dagger ? fmt::format(" (DAgger: the policy acted {:.3f} of the steps)", r.policy_share)
                 : "",
        o.out);
  } catch (const std::exception& e) {
    fmt::print(stderr, "srmt_bc: error: {}\n", e.what());
    return 1;
  }
  return 0;
}

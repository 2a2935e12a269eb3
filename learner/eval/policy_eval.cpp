// Building instances and the policy factory for srmt_eval.
#include "learner/eval/policy_eval.hpp"

#include <fmt/format.h>

#include <memory>
#include <stdexcept>

#include "actor/srmt_policy.hpp"
#include "common/srmt/checkpoint.hpp"
#include "env_server/eval/eval_sets.hpp"

namespace srmt::learner {

std::vector<env::GroupResult> EvaluatePolicy(const PolicyEvalOptions& options) {
  env::EnvConfig base;
  env::EpisodePolicyFactory factory;
  int obs_radius = 0;
  if (!options.checkpoint.empty()) {
    auto model = model::LoadCheckpoint<float>(options.checkpoint);
    if (model.config().obs_size % 2 != 1) {
      throw std::invalid_argument(fmt::format("{}: observation size {} is not odd",
                                              options.checkpoint, model.config().obs_size));
    }
    obs_radius = model.config().obs_size / 2;
    base.observation_type = env::ObservationType::kSrmt;
    factory = actor::SrmtPolicyFactory(model.config(),
                                       std::make_shared<const std::vector<float>>(model.params()),
                                       options.greedy, options.seed);
  } else if (!options.baseline.empty()) {
    factory = env::BaselinePolicyFactory(options.baseline);
  } else {
    throw std::invalid_argument("give --checkpoint W.safetensors or --policy shortest-path|random");
  }
  std::vector<env::EvalInstance> instances;
  if (options.set == "bottleneck") {
    instances = env::BottleneckInstances(
        options.lengths.empty() ? env::BottleneckTestLengths() : options.lengths, options.num_seeds,
        base);
  } else {
    instances = env::InstancesForSet(options.set, options.num_seeds, options.limit, base);
  }
  if (obs_radius > 0) {
    for (auto& inst : instances) inst.config.obs_radius = obs_radius;
  }
  env::EvalOptions eval;
  eval.num_seeds = options.num_seeds;
  eval.num_threads = options.num_threads;
  return env::Summarize(instances, env::RunEvaluation(instances, factory, eval));
}

}  // namespace srmt::learner

// srmt_train's evaluation of the final weights on the Bottleneck training lengths.
#include "learner/trainer/bottleneck_eval.hpp"

#include <memory>

#include "actor/episodes.hpp"
#include "actor/srmt_policy.hpp"
#include "env_server/eval/eval_sets.hpp"

namespace srmt::learner {

std::vector<env::GroupResult> EvaluateOnBottleneck(const LocalTrainingResult& result,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options) {
  const std::vector<int> lengths = actor::BottleneckTrainingLengths(
      int(config.env.bottleneck_min_length), int(config.env.bottleneck_max_length));
  const env::EnvConfig base = actor::EnvConfigFrom(config.env);
  const std::vector<env::EvalInstance> instances =
      env::BottleneckInstances(lengths, options.num_seeds, base);
  env::EvalOptions eval;
  eval.num_threads = options.num_threads;
  const auto episodes = env::RunEvaluation(
      instances,
      actor::SrmtPolicyFactory(
          result.model, std::make_shared<const std::vector<float>>(result.params), options.greedy),
      eval);
  return env::Summarize(instances, episodes);
}

}  // namespace srmt::learner

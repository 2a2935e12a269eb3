// srmt_train's evaluation of the final weights on the Bottleneck training lengths.
#include "learner/trainer/cli/bottleneck_eval.hpp"

#include <memory>

#include "actor/eval/policy_eval.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/eval/eval_sets.hpp"

namespace srmt::learner {

std::vector<env::GroupResult> EvaluateOnBottleneck(const LocalTrainingResult& result,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options) {
  const std::vector<int> lengths = env::BottleneckTrainingLengths(
      int(config.env.bottleneck_min_length), int(config.env.bottleneck_max_length));
  const env::EnvConfig base = env::EnvConfigFrom(config.env);
  return actor::EvaluateSrmt(
      result.model, std::make_shared<const std::vector<float>>(result.params),
      env::BottleneckInstances(lengths, options.num_seeds, base), options.greedy,
      /*seed=*/0, options.num_threads);
}

}  // namespace srmt::learner

// srmt_train's evaluation of the final weights on the Bottleneck training lengths.
#include "learner/trainer/bottleneck_eval.hpp"

#include <memory>

#include "actor/episodes.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "learner/eval/policy_eval.hpp"

namespace srmt::learner {

std::vector<env::GroupResult> EvaluateOnBottleneck(const LocalTrainingResult& result,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options) {
  const std::vector<int> lengths = actor::BottleneckTrainingLengths(
      int(config.env.bottleneck_min_length), int(config.env.bottleneck_max_length));
  const env::EnvConfig base = actor::EnvConfigFrom(config.env);
  return EvaluateSrmt(result.model, std::make_shared<const std::vector<float>>(result.params),
                      env::BottleneckInstances(lengths, options.num_seeds, base), options.greedy,
                      /*seed=*/0, options.num_threads);
}

}  // namespace srmt::learner

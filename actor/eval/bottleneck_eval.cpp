// srmt_train's evaluation of the final weights on the Bottleneck training lengths.
#include "actor/eval/bottleneck_eval.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <memory>

#include "actor/eval/policy_eval.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/eval/eval_sets.hpp"

namespace srmt::actor {
namespace {
constexpr uint64_t kActionSeed = 0;  // the evaluation's action-sampling seed
}  // namespace

std::vector<env::GroupResult> EvaluateOnBottleneck(const TrainedWeights& weights,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options) {
  const std::vector<int> lengths = env::BottleneckTrainingLengths(
      int(config.env.bottleneck_min_length), int(config.env.bottleneck_max_length));
  const env::EnvConfig base = env::EnvConfigFrom(config.env);
  return EvaluateSrmt(weights.model, std::make_shared<const std::vector<float>>(weights.params),
                      env::BottleneckInstances(lengths, options.num_seeds, base), options.greedy,
                      kActionSeed, options.num_threads);
}

env::EvalContext BottleneckEvalContext(const TrainedWeights& weights,
                                       const BottleneckEvalOptions& options) {
  env::EvalContext c;
  c.policy = weights.file.empty() ? std::string("the trained weights") : weights.file;
  // As the final weights' metadata says them (RunFolder::WriteFinalWeights).
  c.weights =
      fmt::format("weights version {}, {} agent-steps", weights.version, weights.agent_steps);
  c.actions =
      options.greedy ? std::string("greedy") : fmt::format("sampled, action seed {}", kActionSeed);
  c.set = "bottleneck (the training lengths)";
  c.seeds = options.num_seeds;
  return c;
}

}  // namespace srmt::actor

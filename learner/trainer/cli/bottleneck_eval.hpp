// The end-of-run evaluation of srmt_train: the trained SRMT policy on the Bottleneck corridor
// lengths it trained on, with the evaluation library's 95% confidence intervals.
#pragma once

#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "env_server/eval/evaluation.hpp"
#include "learner/trainer/cli/local_training.hpp"

namespace srmt::learner {

struct BottleneckEvalOptions {
  int num_seeds = 10;   // seeds 0..num_seeds-1 per length (GenerateBottleneck starts)
  bool greedy = false;  // argmax actions; default: sampled, as the policy acts in training
  int num_threads = 1;
};

// Every training length of config.env (BottleneckTrainingLengths), max_episode_steps 2L + 100,
// the config's observation and reward types. Groups "L=<length>" in length order.
std::vector<env::GroupResult> EvaluateOnBottleneck(const LocalTrainingResult& result,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options);

// The table's context for that evaluation of `result` (`weights_file`: where its weights are,
// or empty).
env::EvalContext BottleneckEvalContext(const LocalTrainingResult& result,
                                       const BottleneckEvalOptions& options,
                                       const std::string& weights_file);

}  // namespace srmt::learner

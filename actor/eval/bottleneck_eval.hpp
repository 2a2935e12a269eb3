// The end-of-run evaluation of srmt_train: trained SRMT weights on the Bottleneck corridor
// lengths they trained on, with the evaluation library's 95% confidence intervals.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/model/config.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::actor {

// The weights evaluated and where they came from (the table's context).
struct TrainedWeights {
  model::ModelConfig model;
  std::vector<float> params;
  int64_t version = 0;
  int64_t agent_steps = 0;
  std::string file;  // where they are saved, or empty
};

struct BottleneckEvalOptions {
  int num_seeds = 10;   // seeds 0..num_seeds-1 per length (GenerateBottleneck starts)
  bool greedy = false;  // argmax actions; default: sampled, as the policy acts in training
  int num_threads = 1;
};

// Every training length of config.env (BottleneckTrainingLengths), max_episode_steps 2L + 100,
// the config's observation and reward types. Groups "L=<length>" in length order.
std::vector<env::GroupResult> EvaluateOnBottleneck(const TrainedWeights& weights,
                                                   const config::Config& config,
                                                   const BottleneckEvalOptions& options);

// The table's context for that evaluation.
env::EvalContext BottleneckEvalContext(const TrainedWeights& weights,
                                       const BottleneckEvalOptions& options);

}  // namespace srmt::actor

// srmt_eval's work: a trained SRMT checkpoint (or a baseline policy) evaluated on the Bottleneck
// lengths or a benchmark set, as tables, CSV/JSON and metric plots.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/model/config.hpp"
#include "env_server/benchmark/lmapf_suite.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::actor {

struct PolicyEvalOptions {
  std::string checkpoint;  // SRMT weights (safetensors); empty: use `baseline`
  std::string baseline;    // "shortest-path" or "random" when no checkpoint
  std::string set = "bottleneck";
  std::vector<int> lengths;  // Bottleneck lengths; empty: the paper's 3..50 and 100..1000
  int num_seeds = 10;
  int limit = 0;  // benchmark sets: instances per group (0: all)
  int num_threads = 2;
  bool greedy = false;       // argmax actions instead of sampling
  uint64_t seed = 0;         // action-sampling seed
  float temperature = 1.0f;  // sampled actions from softmax(logits / temperature)
  // Checkpoints: the planner of the SRMT observation's path channel the policy was trained with
  // ("follower" for SRMT-FlwrPlan; a checkpoint does not record it).
  std::string path_planner = "shortest";
  // Checkpoints: CS-PIBT over the policy's actions (SrmtEpisodePolicy's shield).
  bool shield = false;
};

// The SRMT policy with `params` (the model's layout order) on `instances`, grouped. Every
// instance's observation window is set to the model's (a benchmark set's own obs_radius is
// replaced); the observation type stays the instance's.
std::vector<env::GroupResult> EvaluateSrmt(const model::ModelConfig& config,
                                           std::shared_ptr<const std::vector<float>> params,
                                           std::vector<env::EvalInstance> instances, bool greedy,
                                           uint64_t seed, int num_threads, float temperature = 1.0f,
                                           bool shield = false);

// The POGEMA benchmark's LMAPF suite (RunLmapfSuite) with the checkpoint (its observation
// window, the SRMT observation) or the baseline of `options`; the method is named
// `suite.method`, else the checkpoint's file stem or the baseline's name.
env::SixMetrics EvaluateLmapfSuite(const PolicyEvalOptions& options, env::LmapfSuiteOptions suite,
                                   std::ostream& os);

// Runs the evaluation and returns its groups: a checkpoint through EvaluateSrmt with the SRMT
// observation, or a baseline.
std::vector<env::GroupResult> EvaluatePolicy(const PolicyEvalOptions& options);

// The table's context for `options`: the policy or checkpoint (with its weights version and
// agent-steps when its metadata has them), sampled / greedy / temperature and action seed, the
// set, seeds per instance, the path planner.
env::EvalContext PolicyEvalContext(const PolicyEvalOptions& options);

// "weights version 60, 1200128 agent-steps" from a checkpoint's metadata ("" when absent).
std::string DescribeWeights(const std::string& checkpoint);

}  // namespace srmt::actor

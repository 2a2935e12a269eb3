// Building instances and the policy factory for srmt_eval.
#include "actor/eval/policy_eval.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "actor/srmt_policy.hpp"
#include "common/model/checkpoint.hpp"
#include "common/safetensors/safetensors.hpp"
#include "env_server/eval/eval_sets.hpp"

namespace srmt::actor {

std::vector<env::GroupResult> EvaluateSrmt(const model::ModelConfig& config,
                                           std::shared_ptr<const std::vector<float>> params,
                                           std::vector<env::EvalInstance> instances, bool greedy,
                                           uint64_t seed, int num_threads, float temperature,
                                           bool shield) {
  if (config.obs_size % 2 != 1) {
    throw std::invalid_argument(
        fmt::format("model observation size {} is not odd", config.obs_size));
  }
  for (auto& inst : instances) inst.config.obs_radius = config.obs_size / 2;
  env::EvalOptions eval;
  eval.num_threads = num_threads;
  const auto episodes = env::RunEvaluation(
      instances,
      actor::SrmtPolicyFactory(config, std::move(params), greedy, seed, temperature, shield), eval);
  return env::Summarize(instances, episodes);
}

env::SixMetrics EvaluateLmapfSuite(const PolicyEvalOptions& options, env::LmapfSuiteOptions suite,
                                   std::ostream& os) {
  if (options.checkpoint.empty() && options.baseline.empty()) {
    throw std::invalid_argument("give --checkpoint W.safetensors or --policy NAME");
  }
  suite.num_threads = options.num_threads;
  suite.limit = options.limit;
  if (options.checkpoint.empty()) {
    if (suite.method.empty()) suite.method = options.baseline;
    return env::RunLmapfSuite(suite, env::BaselinePolicyFactory(options.baseline), {}, os);
  }
  if (suite.method.empty())
    suite.method = std::filesystem::path(options.checkpoint).stem().string();
  const auto model = model::LoadCheckpoint<float>(options.checkpoint);
  const model::ModelConfig config = model.config();
  if (config.obs_size % 2 != 1) {
    throw std::invalid_argument(
        fmt::format("model observation size {} is not odd", config.obs_size));
  }
  const env::PathPlanner planner = env::ParsePathPlanner(options.path_planner, "--path-planner");
  const auto adjust = [&](env::EvalInstance& inst) {
    inst.config.obs_radius = config.obs_size / 2;
    inst.config.observation_type = env::ObservationType::kSrmt;
    inst.config.path_planner = planner;
  };
  return env::RunLmapfSuite(
      suite,
      actor::SrmtPolicyFactory(config, std::make_shared<const std::vector<float>>(model.params()),
                               options.greedy, options.seed, options.temperature, options.shield),
      adjust, os);
}

std::vector<env::GroupResult> EvaluatePolicy(const PolicyEvalOptions& options) {
  if (options.checkpoint.empty() && options.baseline.empty()) {
    throw std::invalid_argument("give --checkpoint W.safetensors or --policy shortest-path|random");
  }
  // A checkpoint does not record its training config: its policy sees the SRMT observation.
  env::EnvConfig base;
  if (!options.checkpoint.empty()) {
    base.observation_type = env::ObservationType::kSrmt;
    base.path_planner = env::ParsePathPlanner(options.path_planner, "--path-planner");
  }
  std::vector<env::EvalInstance> instances =
      env::InstancesForSet(options.set, options.num_seeds, options.limit, base, options.lengths);
  if (!options.checkpoint.empty()) {
    const auto model = model::LoadCheckpoint<float>(options.checkpoint);
    return EvaluateSrmt(model.config(), std::make_shared<const std::vector<float>>(model.params()),
                        std::move(instances), options.greedy, options.seed, options.num_threads,
                        options.temperature, options.shield);
  }
  env::EvalOptions eval;
  eval.num_seeds = options.num_seeds;
  eval.num_threads = options.num_threads;
  return env::Summarize(
      instances, env::RunEvaluation(instances, env::BaselinePolicyFactory(options.baseline), eval));
}

std::string DescribeWeights(const std::string& checkpoint) {
  const auto file = safetensors::File::Read(checkpoint);
  const auto& meta = file.metadata();
  std::string out;
  if (auto it = meta.find("weights_version"); it != meta.end()) {
    out = "weights version " + it->second;
  }
  if (auto it = meta.find("agent_steps"); it != meta.end()) {
    out += (out.empty() ? "" : ", ") + it->second + " agent-steps";
  }
  return out;
}

env::EvalContext PolicyEvalContext(const PolicyEvalOptions& options) {
  env::EvalContext c;
  c.set = options.set;
  c.seeds = options.num_seeds;
  if (options.checkpoint.empty()) {
    c.policy = options.baseline;
    return c;
  }
  c.policy = options.checkpoint;
  c.weights = DescribeWeights(options.checkpoint);
  c.actions = options.greedy ? std::string("greedy")
              : options.temperature == 1.0f
                  ? std::string("sampled")
                  : fmt::format("sampled at T = {:g}", options.temperature);
  if (!options.greedy) c.actions += fmt::format(", action seed {}", options.seed);
  if (options.path_planner != "shortest") c.extra = "path planner " + options.path_planner;
  if (options.shield) c.extra += std::string(c.extra.empty() ? "" : ", ") + "CS-PIBT shield";
  return c;
}

}  // namespace srmt::actor

// The trained SRMT policy as an evaluation EpisodePolicy: memory, history and shared memory
// kept as the rollout worker keeps them, greedy or sampled actions.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/model/agent_memory.hpp"
#include "common/model/model.hpp"
#include "common/util/rng.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::actor {

class SrmtEpisodePolicy : public env::EpisodePolicy {
 public:
  // `params` in the model's layout order. greedy: argmax actions, else sampled with an RNG
  // seeded per episode from (seed, episode seed) from softmax(logits / temperature) (1: the
  // policy as trained; below 1 sharper, towards greedy).
  SrmtEpisodePolicy(const model::ModelConfig& config, const std::vector<float>& params, bool greedy,
                    uint64_t seed = 0, float temperature = 1.0f);

  void BeginEpisode(const env::Environment& env, uint64_t seed) override;
  void Act(const env::Environment& env, const env::StepOutput& obs,
           std::span<int32_t> actions) override;

 private:
  model::SrmtModel<float> model_;
  bool greedy_;
  uint64_t seed_;
  float inv_temperature_;
  std::vector<float> scaled_;  // one agent's logits / temperature
  util::Rng rng_;
  std::unique_ptr<model::AgentMemory> memory_;  // one env, sized per episode's agent count
  std::vector<float> logits_, values_, new_memory_, encoding_;
};

// One SrmtEpisodePolicy per evaluation thread, each with its own copy of the model.
env::EpisodePolicyFactory SrmtPolicyFactory(const model::ModelConfig& config,
                                            std::shared_ptr<const std::vector<float>> params,
                                            bool greedy, uint64_t seed = 0,
                                            float temperature = 1.0f);

}  // namespace srmt::actor

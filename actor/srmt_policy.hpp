// The trained SRMT policy as an evaluation EpisodePolicy: memory, history and shared memory
// kept as the rollout worker keeps them, greedy or sampled actions.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/model/agent_memory.hpp"
#include "common/model/model.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/pibt.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::actor {

class SrmtEpisodePolicy : public env::EpisodePolicy {
 public:
  // `params` in the model's layout order. greedy: argmax actions, else sampled with an RNG
  // seeded per episode from (seed, episode seed) from softmax(logits / temperature) (1: the
  // policy as trained; below 1 sharper, towards greedy).
  // shield: CS-PIBT (env::PibtPolicy::SetPreferences) turns the actions into a plan free of
  // collisions, each agent trying its chosen action first, then the rest by probability.
  SrmtEpisodePolicy(const model::ModelConfig& config, const std::vector<float>& params, bool greedy,
                    uint64_t seed = 0, float temperature = 1.0f, bool shield = false);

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
  std::unique_ptr<env::PibtPolicy> shield_;  // null: the policy's actions as they are
  env::PolicyView view_;
  std::vector<float> preferences_;  // (A x actions) the shield's
};

// One SrmtEpisodePolicy per evaluation thread, each with its own copy of the model.
env::EpisodePolicyFactory SrmtPolicyFactory(const model::ModelConfig& config,
                                            std::shared_ptr<const std::vector<float>> params,
                                            bool greedy, uint64_t seed = 0,
                                            float temperature = 1.0f, bool shield = false);

}  // namespace srmt::actor

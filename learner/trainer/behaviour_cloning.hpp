// Behaviour cloning of a planner (PIBT or Follower's planner) into the SRMT policy, as a warm
// start for PPO (MAPF-GPT learns from LaCAM the same way): the expert acts in the experiment's
// environments while the model runs alongside to carry its memory, history and shared memory;
// the policy head learns the expert's actions (cross-entropy) and the value head the n-step
// returns of the experiment's reward under the expert.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>

#include "common/config/config.hpp"

namespace srmt::learner {

struct BehaviourCloningOptions {
  config::Config config;              // env (maps, agents, observation), model, ppo.gamma, seed
  std::string expert = "pibt";        // a baseline of env/policies.hpp
  int64_t max_env_steps = 2'000'000;  // agent-steps of expert experience
  double max_seconds = 0.0;           // > 0: stop after this long as well
  int num_envs = 4;                   // environments stepped together
  int rollout = 16;                   // steps collected per update
  int epochs = 2;                     // gradient steps on each collection
  double learning_rate = 1e-3;
  double value_loss_coeff = 0.5;
  double max_grad_norm = 4.0;
  // DAgger (Ross et al., 2011): the states come from a mix of the expert and the policy being
  // trained, always labelled with the expert's action. Each agent's step is the expert's with
  // probability beta, else the policy's (sampled from its logits); beta falls linearly from 1
  // to 0 over the first `dagger_ramp` of max_env_steps, then stays 0. false: plain cloning
  // (the expert acts throughout, beta = 1).
  bool dagger = false;
  double dagger_ramp = 0.5;
  std::string init_weights;          // start from these weights (same model), e.g. an earlier
                                     // cloning with fewer agents
  std::string out;                   // the weights (safetensors); empty: not written
  std::ostream* progress = nullptr;  // progress lines every progress_every_s
  double progress_every_s = 5.0;
  // Set from outside (a signal handler) to stop early; the weights so far are still written.
  const std::atomic<bool>* stop = nullptr;
};

struct BehaviourCloningResult {
  int64_t samples = 0;    // agent-steps of expert experience trained on
  int64_t updates = 0;    // gradient steps
  double loss = 0.0;      // cross-entropy of the last collection (before its updates)
  double accuracy = 0.0;  // share of the last collection's expert actions the policy's argmax
                          // matched (before its updates)
  double seconds = 0.0;
  double expert_throughput = 0.0;  // goals per step of the finished collection episodes,
                                   // averaged (the expert's alone without DAgger)
  double policy_share = 0.0;       // share of the agent-steps the policy acted (DAgger)
};

// Throws std::invalid_argument naming the option or key at fault.
BehaviourCloningResult RunBehaviourCloning(const BehaviourCloningOptions& options);

}  // namespace srmt::learner

// SRMT inference for one evaluation environment at a time.
#include "actor/srmt_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/model/action_sampling.hpp"
#include "common/util/check.hpp"

namespace srmt::actor {

SrmtEpisodePolicy::SrmtEpisodePolicy(const model::ModelConfig& config,
                                     const std::vector<float>& params, bool greedy, uint64_t seed,
                                     float temperature, bool shield)
    : model_(config), greedy_(greedy), seed_(seed), inv_temperature_(1.0f / temperature) {
  if (shield) shield_ = std::make_unique<env::PibtPolicy>();
  SRMT_CHECK(temperature > 0.0f && std::isfinite(temperature));
  SRMT_CHECK_EQ(params.size(), model_.params().size());
  scaled_.assign(size_t(config.num_actions), 0.0f);
  model_.params() = params;
}

void SrmtEpisodePolicy::BeginEpisode(const env::Environment& env, uint64_t seed) {
  const model::ModelConfig& m = model_.config();
  SRMT_CHECK_EQ(env.window(), m.obs_size);
  if (!memory_ || memory_->num_agents() != env.num_agents()) {
    memory_ =
        std::make_unique<model::AgentMemory>(1, env.num_agents(), m.hidden_size, m.history_len);
    const size_t rows = size_t(env.num_agents());
    logits_.assign(rows * m.num_actions, 0.0f);
    values_.assign(rows, 0.0f);
    new_memory_.assign(rows * m.hidden_size, 0.0f);
    encoding_.assign(rows * m.hidden_size, 0.0f);
  }
  memory_->StartEpisode(0);
  rng_.Seed(util::DeriveSeed(seed_, seed));
  if (shield_) shield_->Reset(util::DeriveSeed(seed_, seed));
}

void SrmtEpisodePolicy::Act(const env::Environment& env, const env::StepOutput& obs,
                            std::span<int32_t> actions) {
  const model::ModelConfig& m = model_.config();
  const int A = env.num_agents();
  SRMT_CHECK(memory_ != nullptr);
  SRMT_CHECK_EQ(actions.size(), size_t(A));
  if (shield_) preferences_.resize(size_t(A) * m.num_actions);
  model_.Infer(memory_->Batch(obs.observations.data()),
               {logits_.data(), values_.data(), new_memory_.data(), encoding_.data()});
  for (int a = 0; a < A; ++a) {
    const float* lg = logits_.data() + size_t(a) * m.num_actions;
    if (!greedy_ && inv_temperature_ != 1.0f) {
      for (int k = 0; k < m.num_actions; ++k) scaled_[size_t(k)] = lg[k] * inv_temperature_;
      lg = scaled_.data();
    }
    actions[size_t(a)] = greedy_ ? model::GreedyAction(lg, m.num_actions).action
                                 : model::SampleAction(lg, m.num_actions, rng_).action;
    if (shield_) {
      float* pref = preferences_.data() + size_t(a) * m.num_actions;
      std::copy_n(lg, m.num_actions, pref);
      pref[actions[size_t(a)]] = std::numeric_limits<float>::infinity();  // the chosen first
    }
  }
  if (shield_) {
    shield_->SetPreferences(preferences_, m.num_actions);
    shield_->Act(view_.Read(env), actions);
  }
  memory_->Update(new_memory_, encoding_);
}

env::EpisodePolicyFactory SrmtPolicyFactory(const model::ModelConfig& config,
                                            std::shared_ptr<const std::vector<float>> params,
                                            bool greedy, uint64_t seed, float temperature,
                                            bool shield) {
  SRMT_CHECK(params != nullptr);
  return [config, params, greedy, seed, temperature,
          shield]() -> std::unique_ptr<env::EpisodePolicy> {
    return std::make_unique<SrmtEpisodePolicy>(config, *params, greedy, seed, temperature, shield);
  };
}

}  // namespace srmt::actor

// Generalised advantage estimation and value targets over rollout chunks (Sample Factory's).
#pragma once

#include <cstdint>

namespace srmt::learner {

class RunningMeanStd;

// Sample Factory's rl_utils.gae_advantages for K trajectories of T steps, trajectory-major
// (SF's [E, T] layout). values carry one extra column: values[k*(T+1) + T] is the bootstrap
// value of the state after the last step. valids likewise has T+1 columns. A done at step t
// cuts both the bootstrap of delta_t and the discounted sum at t:
//   delta_t = (r_t - V_t) * valid_t + (1 - done_t) * gamma * V_{t+1} * valid_{t+1}
//   A_t     = delta_t + (gamma*lambda if valid_t else 1) * (1 - done_t) * A_{t+1},  A_T = 0.
// Values must be in return units (denormalised). Writes (does not add) advantages.
template <typename T>
void gae_advantages(T* advantages,          // (K,T)
                    const T* rewards,       // (K,T)
                    const uint8_t* dones,   // (K,T) 0/1
                    const T* values,        // (K,T+1)
                    const uint8_t* valids,  // (K,T+1) 0/1
                    double gamma, double gae_lambda, int64_t K, int64_t T_steps);

struct AdvantagesConfig {
  double gamma = 0.99;
  double gae_lambda = 0.95;
  // SF value_bootstrap: on a time-out that ends an episode add gamma * V_t to r_t.
  bool value_bootstrap = false;
};

// Sample Factory's Learner._prepare_batch from the values onward. Call it once per training
// iteration on that iteration's whole experience (all K chunks), as SF does, so that the
// returns normaliser sees the batch in one update:
//  1. valid_T := valid_{T-1} (SF uses the previous step's validity for the bootstrap column);
//  2. values are denormalised with returns_normalizer when it is not nullptr (the value head
//     predicts normalised returns), otherwise used as is;
//  3. value_bootstrap: r_t += gamma * V_t * time_out_t * done_t;
//  4. advantages = gae_advantages(...); returns = advantages + valid_t * V_t;
//  5. with returns_normalizer: its statistics are updated on all K*T returns (valid or not,
//     as SF) and the returns are normalised in place.
// The advantages stay unnormalised (normalised per minibatch by the PPO loss). Writes its
// outputs. time_outs may be nullptr when value_bootstrap is off.
void compute_advantages_returns(float* advantages,         // (K,T)
                                float* returns,            // (K,T)
                                const float* rewards,      // (K,T)
                                const uint8_t* dones,      // (K,T)
                                const uint8_t* time_outs,  // (K,T)
                                const float* values,       // (K,T+1) as the value head output
                                const uint8_t* valids,     // (K,T)
                                const AdvantagesConfig& config, RunningMeanStd* returns_normalizer,
                                int64_t K, int64_t T_steps);

}  // namespace srmt::learner

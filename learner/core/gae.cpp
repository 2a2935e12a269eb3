// Generalised advantage estimation and value targets over rollout chunks (Sample Factory's).
#include "learner/core/gae.hpp"

#include <vector>

#include "common/util/check.hpp"
#include "learner/core/running_mean_std.hpp"

namespace srmt::learner {

template <typename T>
void gae_advantages(T* advantages, const T* rewards, const uint8_t* dones, const T* values,
                    const uint8_t* valids, double gamma, double gae_lambda, int64_t K,
                    int64_t T_steps) {
  SRMT_CHECK_GE(K, int64_t(0));
  SRMT_CHECK_GE(T_steps, int64_t(1));
  const T g = static_cast<T>(gamma);
  const T discount = static_cast<T>(gamma * gae_lambda);
  for (int64_t k = 0; k < K; ++k) {
    const T* r = rewards + k * T_steps;
    const uint8_t* d = dones + k * T_steps;
    const T* v = values + k * (T_steps + 1);
    const uint8_t* valid = valids + k * (T_steps + 1);
    T* adv = advantages + k * T_steps;
    T cumulative = T(0);
    for (int64_t t = T_steps - 1; t >= 0; --t) {
      const T not_done = d[t] ? T(0) : T(1);
      const T valid_t = valid[t] ? T(1) : T(0);
      const T valid_next = valid[t + 1] ? T(1) : T(0);
      const T delta = (r[t] - v[t]) * valid_t + not_done * (g * v[t + 1] * valid_next);
      // SF does not discount over invalid steps so a part of a trajectory can be skipped.
      const T discount_valid = discount * valid_t + (T(1) - valid_t);
      cumulative = delta + discount_valid * cumulative * not_done;
      adv[t] = cumulative;
    }
  }
}

template void gae_advantages<float>(float*, const float*, const uint8_t*, const float*,
                                    const uint8_t*, double, double, int64_t, int64_t);
template void gae_advantages<double>(double*, const double*, const uint8_t*, const double*,
                                     const uint8_t*, double, double, int64_t, int64_t);

void compute_advantages_returns(float* advantages, float* returns, const float* rewards,
                                const uint8_t* dones, const uint8_t* time_outs, const float* values,
                                const uint8_t* valids, const AdvantagesConfig& config,
                                RunningMeanStd* returns_normalizer, int64_t K, int64_t T_steps) {
  SRMT_CHECK_GE(T_steps, int64_t(1));
  SRMT_CHECK(!config.value_bootstrap || time_outs != nullptr, "value_bootstrap needs time_outs");
  const int64_t n = K * T_steps;
  std::vector<uint8_t> valids_ext(static_cast<size_t>(K * (T_steps + 1)));
  for (int64_t k = 0; k < K; ++k) {
    for (int64_t t = 0; t < T_steps; ++t) {
      valids_ext[k * (T_steps + 1) + t] = valids[k * T_steps + t] ? 1 : 0;
    }
    valids_ext[k * (T_steps + 1) + T_steps] = valids[k * T_steps + T_steps - 1] ? 1 : 0;
  }
  std::vector<float> denormalized_values(values, values + K * (T_steps + 1));
  if (returns_normalizer != nullptr) {
    returns_normalizer->Denormalize(denormalized_values.data(),
                                    static_cast<int64_t>(denormalized_values.size()));
  }
  std::vector<float> r(rewards, rewards + n);
  if (config.value_bootstrap) {
    const float g = static_cast<float>(config.gamma);
    for (int64_t k = 0; k < K; ++k) {
      for (int64_t t = 0; t < T_steps; ++t) {
        const int64_t i = k * T_steps + t;
        if (time_outs[i] && dones[i]) r[i] += g * denormalized_values[k * (T_steps + 1) + t];
      }
    }
  }
  gae_advantages<float>(advantages, r.data(), dones, denormalized_values.data(), valids_ext.data(),
                        config.gamma, config.gae_lambda, K, T_steps);
  for (int64_t k = 0; k < K; ++k) {
    for (int64_t t = 0; t < T_steps; ++t) {
      const int64_t i = k * T_steps + t;
      returns[i] = advantages[i] + (valids[i] ? denormalized_values[k * (T_steps + 1) + t] : 0.0f);
    }
  }
  if (returns_normalizer != nullptr) {
    returns_normalizer->Update(returns, n);
    returns_normalizer->Normalize(returns, n);
  }
}

}  // namespace srmt::learner

// PPO loss over a minibatch, forward and backward w.r.t. action logits and values (Sample
// Factory's).
#pragma once

#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

namespace srmt::learner {

struct PpoLossConfig {
  double ppo_clip_ratio = 0.2;  // e; ratio clipped to [1/(1+e), 1+e]
  double ppo_clip_value = 1.0;  // max |V - V_old| before the value is clipped
  double value_loss_coeff = 0.5;
  double exploration_loss_coeff = 0.0156;  // entropy bonus
};

// SF clamps the importance ratio to this range before the surrogate (noise guard).
inline constexpr double kRatioMin = 0.05;
inline constexpr double kRatioMax = 20.0;
// SF's floor on the per-minibatch advantage std.
inline constexpr double kAdvantageStdMin = 1e-7;

// Every term as SF's Learner reports it; means are over the valid samples only.
struct PpoLossStats {
  double loss = 0.0;              // policy_loss + exploration_loss + value_loss
  double policy_loss = 0.0;       // -mean(min(r*A, clip(r)*A))
  double value_loss = 0.0;        // coeff * mean(max((V-R)^2, (Vc-R)^2))
  double exploration_loss = 0.0;  // -coeff * mean(entropy)
  double entropy = 0.0;           // mean entropy of pi_new
  double kl_divergence = 0.0;     // mean KL(pi_new || pi_behaviour)
  double kl_divergence_max = 0.0;
  double fraction_clipped = 0.0;  // mean of [r < 1/(1+e)] + [r > 1+e]
  double ratio_mean = 0.0;        // mean |1 - r|
  double ratio_min = 0.0;
  double ratio_max = 0.0;
  double adv_mean = 0.0;  // of the unnormalised advantages
  double adv_std = 0.0;   // unbiased, before the 1e-7 floor
  int64_t num_valid = 0;
};

// Sample Factory's Learner._calculate_losses for a categorical policy, per valid sample i
// (M valid samples, e = ppo_clip_ratio):
//   lp = log_softmax(logits_i); r = clamp(exp(lp[a_i] - old_log_prob_i), 0.05, 20)
//   A = (adv_i - mean(adv)) / max(std(adv), 1e-7)   (mean, unbiased std over valid samples)
//   policy_loss      = -1/M sum min(r A, clamp(r, 1/(1+e), 1+e) A)
//   exploration_loss = -coeff_H / M sum H(softmax(logits_i))
//   Vc = V_old + clamp(V - V_old, -c_v, c_v)
//   value_loss       = coeff_V / M sum max((V - R)^2, (Vc - R)^2)
// The normalised advantages, returns and old values are constants (no gradient), as in SF.
// Gradients follow torch's autograd conventions exactly: clamp passes the gradient on the
// closed interval, min/max split it evenly on ties.
// d_logits/d_values: the gradient of `loss` is ADDED (llm.c style); either may be nullptr
// to skip the backward pass. Invalid samples (valids[i] == 0) get no gradient and enter no
// statistic; their actions and old log-probs are never read. Deviations from SF, where SF
// would produce NaN: M == 0 gives all-zero stats and no gradient; M == 1 gives std 0.
// old_logits are the behaviour policy's logits (for KL only). valids may be nullptr (all
// valid).
template <typename T>
PpoLossStats ppo_loss_forward_backward(T* d_logits,             // (N,A) or nullptr
                                       T* d_values,             // (N) or nullptr
                                       const T* logits,         // (N,A)
                                       const T* values,         // (N)
                                       const int32_t* actions,  // (N)
                                       const T* old_log_probs,  // (N)
                                       const T* old_logits,     // (N,A)
                                       const T* old_values,     // (N)
                                       const T* advantages,     // (N) unnormalised
                                       const T* returns,        // (N) value targets
                                       const uint8_t* valids,   // (N) or nullptr
                                       const PpoLossConfig& config, int64_t N, int64_t A);

// The same loss over a minibatch whose network outputs arrive in chunks of rows (the
// model's TrainStep): the advantage normalisation and M are fixed for the whole minibatch
// first, each chunk then adds its gradient (already scaled by 1/M) and its sums, and the
// stats are read at the end. Chunked and whole evaluation give the same numbers:
//   const PpoAdvantageNorm norm = ppo_advantage_norm(advantages, valids, N);
//   PpoLossSums sums;
//   per chunk [r0, r0+n): ppo_loss_chunk_forward_backward(sums, d_logits + r0*A, ...,
//                                                        valids + r0, norm, config, n, A);
//   const PpoLossStats stats = ppo_loss_stats(sums, norm, config);
struct PpoAdvantageNorm {
  double adv_mean = 0.0;
  double adv_std = 0.0;   // unbiased, before the 1e-7 floor; 0 with fewer than 2 samples
  int64_t num_valid = 0;  // M
};

template <typename T>
PpoAdvantageNorm ppo_advantage_norm(const T* advantages,    // (N)
                                    const uint8_t* valids,  // (N) or nullptr
                                    int64_t N);

// Running sums over the chunks of one minibatch.
struct PpoLossSums {
  double policy = 0.0;  // sum of min(r A, clip(r) A)
  double value = 0.0;   // sum of max(...)
  double entropy = 0.0;
  double kl = 0.0;
  double clipped = 0.0;    // count of clipped ratios
  double ratio_dev = 0.0;  // sum |1 - r|
  double kl_max = 0.0;
  double ratio_min = 0.0;
  double ratio_max = 0.0;
  int64_t num_valid = 0;  // valid samples seen so far
};

template <typename T>
void ppo_loss_chunk_forward_backward(PpoLossSums& sums,
                                     T* d_logits,             // (n,A) or nullptr
                                     T* d_values,             // (n) or nullptr
                                     const T* logits,         // (n,A)
                                     const T* values,         // (n)
                                     const int32_t* actions,  // (n)
                                     const T* old_log_probs,  // (n)
                                     const T* old_logits,     // (n,A)
                                     const T* old_values,     // (n)
                                     const T* advantages,     // (n) unnormalised
                                     const T* returns,        // (n)
                                     const uint8_t* valids,   // (n) or nullptr
                                     const PpoAdvantageNorm& norm, const PpoLossConfig& config,
                                     int64_t n, int64_t A);

// Adds `part` (one chunk of rows) into `into`: sums add, extremes combine; a part without valid
// samples changes nothing.
void merge_loss_sums(PpoLossSums& into, const PpoLossSums& part);

// The per-chunk sums of one minibatch from threads that finish in any order, added in row
// order: floating-point sums in arrival order would make the KL (and so the adaptive lr) differ
// in the last bits from run to run. Add is thread-safe.
class RowOrderedLossSums {
 public:
  void Add(int64_t first_row, const PpoLossSums& part);
  // Every part so far, merged in the order of their first rows.
  PpoLossSums Total() const;
  // Every part so far (first row, sums), in no particular order.
  std::vector<std::pair<int64_t, PpoLossSums>> Parts() const;

 private:
  mutable std::mutex mu_;
  std::vector<std::pair<int64_t, PpoLossSums>> parts_;
};

// Checks that the chunks covered every valid sample of the minibatch (sums.num_valid ==
// norm.num_valid) and turns the sums into means.
PpoLossStats ppo_loss_stats(const PpoLossSums& sums, const PpoAdvantageNorm& norm,
                            const PpoLossConfig& config);

}  // namespace srmt::learner

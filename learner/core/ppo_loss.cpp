// PPO loss over a minibatch, forward and backward w.r.t. action logits and values (Sample
// Factory's).
#include "learner/core/ppo_loss.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/util/check.hpp"

namespace srmt::learner {
namespace {

// d min(a, b) / d(a, b) as torch.minimum's backward: the whole gradient to the smaller
// argument, half to each on a tie. Returns the share of a; b gets 1 - share.
double min_share_of_first(double a, double b) {
  if (a < b) return 1.0;
  if (a > b) return 0.0;
  return 0.5;
}

bool is_valid(const uint8_t* valids, int64_t i) { return valids == nullptr || valids[i] != 0; }

}  // namespace

template <typename T>
PpoAdvantageNorm ppo_advantage_norm(const T* advantages, const uint8_t* valids, int64_t N) {
  SRMT_CHECK_GE(N, int64_t(0));
  PpoAdvantageNorm norm;
  double sum = 0.0;
  for (int64_t i = 0; i < N; ++i) {
    if (!is_valid(valids, i)) continue;
    sum += advantages[i];
    ++norm.num_valid;
  }
  if (norm.num_valid == 0) return norm;
  norm.adv_mean = sum / static_cast<double>(norm.num_valid);
  double sq = 0.0;
  for (int64_t i = 0; i < N; ++i) {
    if (!is_valid(valids, i)) continue;
    const double d = advantages[i] - norm.adv_mean;
    sq += d * d;
  }
  // torch.std_mean is unbiased; with one sample SF would get NaN, we take 0.
  norm.adv_std = norm.num_valid > 1 ? std::sqrt(sq / static_cast<double>(norm.num_valid - 1)) : 0.0;
  return norm;
}

template <typename T>
void ppo_loss_chunk_forward_backward(PpoLossSums& sums, T* d_logits, T* d_values, const T* logits,
                                     const T* values, const int32_t* actions,
                                     const T* old_log_probs, const T* old_logits,
                                     const T* old_values, const T* advantages, const T* returns,
                                     const uint8_t* valids, const PpoAdvantageNorm& norm,
                                     const PpoLossConfig& config, int64_t n, int64_t A) {
  SRMT_CHECK_GE(n, int64_t(0));
  SRMT_CHECK_GE(A, int64_t(1));
  SRMT_CHECK_GT(config.ppo_clip_ratio, 0.0);
  SRMT_CHECK_GT(config.ppo_clip_value, 0.0);
  if (norm.num_valid == 0) return;

  const double adv_scale = 1.0 / std::max(norm.adv_std, kAdvantageStdMin);
  const double clip_high = 1.0 + config.ppo_clip_ratio;
  const double clip_low = 1.0 / clip_high;
  const double clip_value = config.ppo_clip_value;
  const double inv_m = 1.0 / static_cast<double>(norm.num_valid);

  std::vector<double> lp(static_cast<size_t>(A));
  std::vector<double> p(static_cast<size_t>(A));
  for (int64_t i = 0; i < n; ++i) {
    if (!is_valid(valids, i)) continue;
    const T* z = logits + i * A;
    const T* z_old = old_logits + i * A;
    const int32_t a = actions[i];
    SRMT_CHECK(a >= 0 && a < A, "sample {} action {} outside [0, {})", i, a, A);

    // log_softmax of the new and the behaviour logits.
    double z_max = z[0];
    for (int64_t j = 1; j < A; ++j) z_max = std::max(z_max, static_cast<double>(z[j]));
    double sum_exp = 0.0;
    for (int64_t j = 0; j < A; ++j) sum_exp += std::exp(z[j] - z_max);
    const double log_z = z_max + std::log(sum_exp);
    double zo_max = z_old[0];
    for (int64_t j = 1; j < A; ++j) zo_max = std::max(zo_max, static_cast<double>(z_old[j]));
    double sum_exp_old = 0.0;
    for (int64_t j = 0; j < A; ++j) sum_exp_old += std::exp(z_old[j] - zo_max);
    const double log_z_old = zo_max + std::log(sum_exp_old);

    double entropy = 0.0, kl = 0.0;
    for (int64_t j = 0; j < A; ++j) {
      lp[j] = z[j] - log_z;
      p[j] = std::exp(lp[j]);
      entropy -= p[j] * lp[j];
      kl += p[j] * (lp[j] - (z_old[j] - log_z_old));
    }

    // Importance ratio, clamped against noise, then the clipped surrogate.
    const double ratio_raw = std::exp(lp[a] - static_cast<double>(old_log_probs[i]));
    const double ratio = std::clamp(ratio_raw, kRatioMin, kRatioMax);
    const double adv = (advantages[i] - norm.adv_mean) * adv_scale;
    const double ratio_clipped = std::clamp(ratio, clip_low, clip_high);
    const double surr_unclipped = ratio * adv;
    const double surr_clipped = ratio_clipped * adv;

    // Clipped value loss.
    const double v = values[i];
    const double v_old = old_values[i];
    const double target = returns[i];
    const double dv = v - v_old;
    const double v_clipped = v_old + std::clamp(dv, -clip_value, clip_value);
    const double loss_original = (v - target) * (v - target);
    const double loss_clipped = (v_clipped - target) * (v_clipped - target);

    sums.policy += std::min(surr_unclipped, surr_clipped);
    sums.value += std::max(loss_original, loss_clipped);
    sums.entropy += entropy;
    sums.kl += kl;
    sums.clipped += (ratio < clip_low ? 1.0 : 0.0) + (ratio > clip_high ? 1.0 : 0.0);
    sums.ratio_dev += std::abs(1.0 - ratio);
    if (sums.num_valid == 0) {
      sums.kl_max = kl;
      sums.ratio_min = ratio;
      sums.ratio_max = ratio;
    } else {
      sums.kl_max = std::max(sums.kl_max, kl);
      sums.ratio_min = std::min(sums.ratio_min, ratio);
      sums.ratio_max = std::max(sums.ratio_max, ratio);
    }
    ++sums.num_valid;

    if (d_logits != nullptr) {
      // policy_loss = -1/M sum min(u, c), u = r A, c = clamp(r) A.
      const double share_u = min_share_of_first(surr_unclipped, surr_clipped);
      const double g_min = -inv_m;
      const double in_clip_range = (ratio >= clip_low && ratio <= clip_high) ? 1.0 : 0.0;
      const double g_ratio = g_min * share_u * adv + g_min * (1.0 - share_u) * adv * in_clip_range;
      const double in_ratio_range = (ratio_raw >= kRatioMin && ratio_raw <= kRatioMax) ? 1.0 : 0.0;
      const double g_log_prob = g_ratio * in_ratio_range * ratio_raw;
      // exploration_loss = -coeff/M sum H, dH/dz_j = -p_j (lp_j + H).
      const double g_entropy = -config.exploration_loss_coeff * inv_m;
      T* dz = d_logits + i * A;
      for (int64_t j = 0; j < A; ++j) {
        const double d_log_prob = (j == a ? 1.0 : 0.0) - p[j];
        const double d_entropy = -p[j] * (lp[j] + entropy);
        dz[j] += static_cast<T>(g_log_prob * d_log_prob + g_entropy * d_entropy);
      }
    }
    if (d_values != nullptr) {
      // value_loss = coeff/M sum max(lo, lc): the max goes through -min(-lo, -lc).
      const double share_original = min_share_of_first(-loss_original, -loss_clipped);
      const double g = config.value_loss_coeff * inv_m;
      const double in_value_range = (dv >= -clip_value && dv <= clip_value) ? 1.0 : 0.0;
      d_values[i] +=
          static_cast<T>(g * share_original * 2.0 * (v - target) +
                         g * (1.0 - share_original) * 2.0 * (v_clipped - target) * in_value_range);
    }
  }
}

PpoLossStats ppo_loss_stats(const PpoLossSums& sums, const PpoAdvantageNorm& norm,
                            const PpoLossConfig& config) {
  SRMT_CHECK_EQ(sums.num_valid, norm.num_valid);
  PpoLossStats stats;
  stats.num_valid = norm.num_valid;
  if (norm.num_valid == 0) return stats;
  const double inv_m = 1.0 / static_cast<double>(norm.num_valid);
  stats.adv_mean = norm.adv_mean;
  stats.adv_std = norm.adv_std;
  stats.policy_loss = -sums.policy * inv_m;
  stats.value_loss = config.value_loss_coeff * sums.value * inv_m;
  stats.entropy = sums.entropy * inv_m;
  stats.exploration_loss = -config.exploration_loss_coeff * stats.entropy;
  stats.loss = stats.policy_loss + stats.exploration_loss + stats.value_loss;
  stats.kl_divergence = sums.kl * inv_m;
  stats.kl_divergence_max = sums.kl_max;
  stats.fraction_clipped = sums.clipped * inv_m;
  stats.ratio_mean = sums.ratio_dev * inv_m;
  stats.ratio_min = sums.ratio_min;
  stats.ratio_max = sums.ratio_max;
  return stats;
}

template <typename T>
PpoLossStats ppo_loss_forward_backward(T* d_logits, T* d_values, const T* logits, const T* values,
                                       const int32_t* actions, const T* old_log_probs,
                                       const T* old_logits, const T* old_values,
                                       const T* advantages, const T* returns, const uint8_t* valids,
                                       const PpoLossConfig& config, int64_t N, int64_t A) {
  const PpoAdvantageNorm norm = ppo_advantage_norm(advantages, valids, N);
  PpoLossSums sums;
  ppo_loss_chunk_forward_backward(sums, d_logits, d_values, logits, values, actions, old_log_probs,
                                  old_logits, old_values, advantages, returns, valids, norm, config,
                                  N, A);
  return ppo_loss_stats(sums, norm, config);
}

#define SRMT_INSTANTIATE_PPO_LOSS(T)                                                              \
  template PpoAdvantageNorm ppo_advantage_norm<T>(const T*, const uint8_t*, int64_t);             \
  template void ppo_loss_chunk_forward_backward<T>(                                               \
      PpoLossSums&, T*, T*, const T*, const T*, const int32_t*, const T*, const T*, const T*,     \
      const T*, const T*, const uint8_t*, const PpoAdvantageNorm&, const PpoLossConfig&, int64_t, \
      int64_t);                                                                                   \
  template PpoLossStats ppo_loss_forward_backward<T>(                                             \
      T*, T*, const T*, const T*, const int32_t*, const T*, const T*, const T*, const T*,         \
      const T*, const uint8_t*, const PpoLossConfig&, int64_t, int64_t);
SRMT_INSTANTIATE_PPO_LOSS(float)
SRMT_INSTANTIATE_PPO_LOSS(double)
#undef SRMT_INSTANTIATE_PPO_LOSS

void merge_loss_sums(PpoLossSums& into, const PpoLossSums& part) {
  if (part.num_valid == 0) return;
  if (into.num_valid == 0) {
    into.kl_max = part.kl_max;
    into.ratio_min = part.ratio_min;
    into.ratio_max = part.ratio_max;
  } else {
    into.kl_max = std::max(into.kl_max, part.kl_max);
    into.ratio_min = std::min(into.ratio_min, part.ratio_min);
    into.ratio_max = std::max(into.ratio_max, part.ratio_max);
  }
  into.policy += part.policy;
  into.value += part.value;
  into.entropy += part.entropy;
  into.kl += part.kl;
  into.clipped += part.clipped;
  into.ratio_dev += part.ratio_dev;
  into.num_valid += part.num_valid;
}

void RowOrderedLossSums::Add(int64_t first_row, const PpoLossSums& part) {
  std::lock_guard lock(mu_);
  parts_.emplace_back(first_row, part);
}

std::vector<std::pair<int64_t, PpoLossSums>> RowOrderedLossSums::Parts() const {
  std::lock_guard lock(mu_);
  return parts_;
}

PpoLossSums RowOrderedLossSums::Total() const {
  std::vector<std::pair<int64_t, PpoLossSums>> parts;
  {
    std::lock_guard lock(mu_);
    parts = parts_;
  }
  std::sort(parts.begin(), parts.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  PpoLossSums sums;
  for (const auto& [row, part] : parts) merge_loss_sums(sums, part);
  return sums;
}

}  // namespace srmt::learner

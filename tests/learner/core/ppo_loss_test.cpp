// PPO loss and its gradient: a hand-computed minibatch and central finite differences.
#include "learner/core/ppo_loss.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace srmt::learner {
namespace {

constexpr int64_t kA = 5;

// Six samples with uniform logits (p = 0.2, entropy = log 5, dlogp/dz = onehot - 0.2); the
// behaviour log-probs set the ratio of each sample so that every clipping region is visited.
struct HandCase {
  std::vector<double> logits = std::vector<double>(6 * kA, 0.0);
  std::vector<double> old_logits = std::vector<double>(6 * kA, 0.0);
  std::vector<int32_t> actions = {0, 1, 2, 3, 4, 0};
  std::vector<double> ratios = {1.5, 1.0, 0.5, 0.5, 1.5, 30.0};
  std::vector<double> old_log_probs;
  std::vector<double> advantages = {2.0, -1.0, -1.0, 2.0, -1.0, -1.0};  // mean 0, var 2.4
  std::vector<double> values = {2.0, 3.0, 0.5, -2.0, -2.0, 0.0};
  std::vector<double> old_values = std::vector<double>(6, 0.0);
  std::vector<double> returns = {0.0, 3.5, -1.0, -3.0, 0.0, 1.0};
  PpoLossConfig config{0.2, 1.0, 0.5, 0.01};
  HandCase() {
    old_logits[1 * kA + 0] = std::log(2.0);  // behaviour of sample 1: p_old = (1/3, 1/6 x4)
    for (double r : ratios) old_log_probs.push_back(-std::log(5.0) - std::log(r));
  }
};

PpoLossStats RunHand(const HandCase& c, std::vector<double>* d_logits,
                     std::vector<double>* d_values, const uint8_t* valids = nullptr) {
  return ppo_loss_forward_backward<double>(
      d_logits ? d_logits->data() : nullptr, d_values ? d_values->data() : nullptr, c.logits.data(),
      c.values.data(), c.actions.data(), c.old_log_probs.data(), c.old_logits.data(),
      c.old_values.data(), c.advantages.data(), c.returns.data(), valids, c.config,
      static_cast<int64_t>(c.actions.size()), kA);
}

TEST(PpoLoss, HandComputedMinibatch) {
  HandCase c;
  std::vector<double> d_logits(6 * kA, 0.0), d_values(6, 0.0);
  const PpoLossStats s = RunHand(c, &d_logits, &d_values);
  const double sd = std::sqrt(2.4);  // unbiased std of the advantages
  // Normalised advantages A = adv / sd; clip range [1/1.2, 1.2].
  //  s0 r=1.5  A>0: min(1.5A, 1.2A) = 1.2A  clipped, no gradient
  //  s1 r=1.0  A<0: tie -1/sd               gradient A
  //  s2 r=0.5  A<0: min(-0.5, -1/1.2)/sd    clipped, no gradient
  //  s3 r=0.5  A>0: min(1.0, 2/1.2)/sd = 1/sd   unclipped below the range
  //  s4 r=1.5  A<0: min(-1.5, -1.2)/sd      unclipped above the range
  //  s5 r=30 -> 20 A<0: -20/sd              unclipped, but the [0.05, 20] clamp stops it
  const double surrogate_sum = (2.4 - 1.0 - 1.0 / 1.2 + 1.0 - 1.5 - 20.0) / sd;
  EXPECT_NEAR(s.policy_loss, -surrogate_sum / 6.0, 1e-12);
  // value: (v, v_old=0, R) -> max(original, clipped to +-1):
  //  (2, 0): 4 vs 1 -> 4 | (3, 3.5): 0.25 vs 6.25 -> 6.25 | (0.5, -1): 2.25 tie
  //  (-2, -3): 1 vs 4 -> 4 | (-2, 0): 4 vs 1 -> 4 | (0, 1): 1 tie
  EXPECT_NEAR(s.value_loss, 0.5 * (4.0 + 6.25 + 2.25 + 4.0 + 4.0 + 1.0) / 6.0, 1e-12);
  EXPECT_NEAR(s.entropy, std::log(5.0), 1e-12);
  EXPECT_NEAR(s.exploration_loss, -0.01 * std::log(5.0), 1e-12);
  EXPECT_NEAR(s.loss, s.policy_loss + s.value_loss + s.exploration_loss, 1e-12);
  const double kl1 = 0.2 * std::log(0.2 * 3.0) + 0.8 * std::log(0.2 * 6.0);
  EXPECT_NEAR(s.kl_divergence, kl1 / 6.0, 1e-12);
  EXPECT_NEAR(s.kl_divergence_max, kl1, 1e-12);
  EXPECT_NEAR(s.fraction_clipped, 5.0 / 6.0, 1e-12);
  EXPECT_NEAR(s.ratio_mean, (0.5 + 0.0 + 0.5 + 0.5 + 0.5 + 19.0) / 6.0, 1e-12);
  EXPECT_NEAR(s.ratio_min, 0.5, 1e-12);
  EXPECT_NEAR(s.ratio_max, 20.0, 1e-12);
  EXPECT_NEAR(s.adv_mean, 0.0, 1e-12);
  EXPECT_NEAR(s.adv_std, sd, 1e-12);
  EXPECT_EQ(s.num_valid, 6);

  // dL/dlogp_i = -(1/6) * A_i * r_i on the samples with a gradient; entropy's gradient
  // vanishes at the uniform distribution.
  const std::vector<double> g_log_prob = {
      0.0, (1.0 / 6.0) / sd, 0.0, -(1.0 / 6.0) * (2.0 / sd) * 0.5, (1.0 / 6.0) / sd * 1.5, 0.0};
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < kA; ++j) {
      const double expected = g_log_prob[i] * ((j == c.actions[i] ? 1.0 : 0.0) - 0.2);
      EXPECT_NEAR(d_logits[i * kA + j], expected, 1e-12) << i << "," << j;
    }
  }
  // dL/dv = 0.5/6 * 2 * (v - R) through the active branch, zero when the clipped branch
  // wins outside the clip range, and the average of both branches on a tie.
  const double g = 0.5 / 6.0;
  const std::vector<double> expected_d_values = {g * 4.0, 0.0, g * 3.0, 0.0, -g * 4.0, -g * 2.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(d_values[i], expected_d_values[i], 1e-12) << i;
}

TEST(PpoLoss, TiesSplitTheGradientAsTorch) {
  // One sample whose clipped and unclipped value losses tie while the value is outside the
  // clip range: v = 2, v_old = 0, R = 1.5, clip 1 -> (2 - 1.5)^2 == (1 - 1.5)^2. torch.max
  // gives half the gradient to each branch; the clipped branch passes none (clamp saturated),
  // so dL/dv = 0.5 * coeff * 2 * (v - R) / 2.
  const std::vector<double> logits(kA, 0.0), old_logits(kA, 0.0);
  const int32_t action = 0;
  const double old_log_prob = -std::log(5.0), adv = 1.0, value = 2.0, old_value = 0.0, ret = 1.5;
  std::vector<double> d_logits(kA, 0.0);
  double d_value = 0.0;
  const PpoLossConfig config{0.2, 1.0, 0.5, 0.0};
  const PpoLossStats s = ppo_loss_forward_backward<double>(
      d_logits.data(), &d_value, logits.data(), &value, &action, &old_log_prob, old_logits.data(),
      &old_value, &adv, &ret, nullptr, config, 1, kA);
  EXPECT_NEAR(s.value_loss, 0.5 * 0.25, 1e-12);
  EXPECT_NEAR(d_value, 0.5 * 0.5 * 2.0 * 0.5, 1e-12);
  // A single valid sample: std 0, so the normalised advantage and the policy gradient are 0.
  EXPECT_EQ(s.adv_std, 0.0);
  for (double d : d_logits) EXPECT_EQ(d, 0.0);
}

TEST(PpoLoss, BackwardAddsIntoGradientBuffers) {
  HandCase c;
  std::vector<double> d_logits(6 * kA, 0.0), d_values(6, 0.0);
  RunHand(c, &d_logits, &d_values);
  std::vector<double> d_logits2(6 * kA, 1.0), d_values2(6, -1.0);
  RunHand(c, &d_logits2, &d_values2);
  for (size_t i = 0; i < d_logits.size(); ++i) EXPECT_NEAR(d_logits2[i], d_logits[i] + 1.0, 1e-12);
  for (size_t i = 0; i < d_values.size(); ++i) EXPECT_NEAR(d_values2[i], d_values[i] - 1.0, 1e-12);
}

TEST(PpoLoss, InvalidSamplesAreIgnored) {
  HandCase c;
  std::vector<double> d_logits(6 * kA, 0.0), d_values(6, 0.0);
  const PpoLossStats base = RunHand(c, &d_logits, &d_values);
  // Append two invalid samples full of garbage: stats and gradients must not change.
  HandCase m = c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < kA; ++j) {
      m.logits.push_back(nan);
      m.old_logits.push_back(nan);
    }
    m.actions.push_back(-7);
    m.old_log_probs.push_back(nan);
    m.advantages.push_back(1e9);
    m.values.push_back(nan);
    m.old_values.push_back(nan);
    m.returns.push_back(nan);
  }
  const std::vector<uint8_t> valids = {1, 1, 1, 1, 1, 1, 0, 0};
  std::vector<double> md_logits(8 * kA, 0.0), md_values(8, 0.0);
  const PpoLossStats s = RunHand(m, &md_logits, &md_values, valids.data());
  EXPECT_EQ(s.num_valid, 6);
  EXPECT_DOUBLE_EQ(s.loss, base.loss);
  EXPECT_DOUBLE_EQ(s.kl_divergence, base.kl_divergence);
  EXPECT_DOUBLE_EQ(s.adv_std, base.adv_std);
  for (int i = 0; i < 6 * kA; ++i) EXPECT_DOUBLE_EQ(md_logits[i], d_logits[i]);
  for (int i = 6 * kA; i < 8 * kA; ++i) EXPECT_EQ(md_logits[i], 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(md_values[i], d_values[i]);
  EXPECT_EQ(md_values[6], 0.0);
  EXPECT_EQ(md_values[7], 0.0);
}

TEST(PpoLoss, NoValidSamplesGivesZeros) {
  HandCase c;
  const std::vector<uint8_t> valids(6, 0);
  std::vector<double> d_logits(6 * kA, 0.0), d_values(6, 0.0);
  const PpoLossStats s = RunHand(c, &d_logits, &d_values, valids.data());
  EXPECT_EQ(s.num_valid, 0);
  EXPECT_EQ(s.loss, 0.0);
  for (double d : d_logits) EXPECT_EQ(d, 0.0);
  for (double d : d_values) EXPECT_EQ(d, 0.0);
}

TEST(PpoLoss, ForwardOnlyMatchesForwardBackward) {
  HandCase c;
  std::vector<double> d_logits(6 * kA, 0.0), d_values(6, 0.0);
  const PpoLossStats a = RunHand(c, &d_logits, &d_values);
  const PpoLossStats b = RunHand(c, nullptr, nullptr);
  EXPECT_DOUBLE_EQ(a.loss, b.loss);
  EXPECT_DOUBLE_EQ(a.fraction_clipped, b.fraction_clipped);
}

// A random minibatch with every sample at least `margin` away from each kink (clip bounds,
// ratio clamp, value clip, min/max ties), so central differences are exact to O(h^2).
struct RandomCase {
  int64_t N = 24;
  std::vector<double> logits, old_logits, old_log_probs, advantages, values, old_values, returns;
  std::vector<int32_t> actions;
  std::vector<uint8_t> valids;
  PpoLossConfig config{0.2, 0.3, 0.5, 0.05};
};

double LogProb(const double* z, int a) {
  double m = z[0];
  for (int j = 1; j < kA; ++j) m = std::max(m, z[j]);
  double s = 0.0;
  for (int j = 0; j < kA; ++j) s += std::exp(z[j] - m);
  return z[a] - m - std::log(s);
}

RandomCase MakeRandomCase(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> action(0, kA - 1);
  RandomCase c;
  const double margin = 1e-3;
  const double hi = 1.0 + c.config.ppo_clip_ratio, lo = 1.0 / hi;
  for (int64_t i = 0; i < c.N; ++i) {
    while (true) {
      std::vector<double> z(kA), zo(kA);
      for (int j = 0; j < kA; ++j) {
        z[j] = normal(rng);
        zo[j] = z[j] + 0.4 * normal(rng);
      }
      const int a = action(rng);
      const double old_lp = LogProb(zo.data(), a);
      const double r = std::exp(LogProb(z.data(), a) - old_lp);
      const double v_old = normal(rng), v = v_old + 0.5 * normal(rng), ret = normal(rng);
      const double dv = v - v_old;
      const double vc = v_old + std::clamp(dv, -c.config.ppo_clip_value, c.config.ppo_clip_value);
      if (std::abs(r - lo) < margin || std::abs(r - hi) < margin) continue;
      if (std::abs(std::abs(dv) - c.config.ppo_clip_value) < margin) continue;
      if (std::abs(std::abs(dv) - c.config.ppo_clip_value) >= margin &&
          std::abs(dv) > c.config.ppo_clip_value &&
          std::abs((v - ret) * (v - ret) - (vc - ret) * (vc - ret)) < margin) {
        continue;
      }
      c.logits.insert(c.logits.end(), z.begin(), z.end());
      c.old_logits.insert(c.old_logits.end(), zo.begin(), zo.end());
      c.actions.push_back(a);
      c.old_log_probs.push_back(old_lp);
      c.advantages.push_back(normal(rng));
      c.values.push_back(v);
      c.old_values.push_back(v_old);
      c.returns.push_back(ret);
      c.valids.push_back(i % 7 == 3 ? 0 : 1);
      break;
    }
  }
  return c;
}

PpoLossStats RunRandom(const RandomCase& c, std::vector<double>* d_logits,
                       std::vector<double>* d_values) {
  return ppo_loss_forward_backward<double>(
      d_logits ? d_logits->data() : nullptr, d_values ? d_values->data() : nullptr, c.logits.data(),
      c.values.data(), c.actions.data(), c.old_log_probs.data(), c.old_logits.data(),
      c.old_values.data(), c.advantages.data(), c.returns.data(), c.valids.data(), c.config, c.N,
      kA);
}

TEST(PpoLoss, GradientMatchesFiniteDifferences) {
  for (unsigned seed : {1u, 2u, 3u}) {
    RandomCase c = MakeRandomCase(seed);
    std::vector<double> d_logits(c.N * kA, 0.0), d_values(c.N, 0.0);
    const PpoLossStats s = RunRandom(c, &d_logits, &d_values);
    ASSERT_GT(s.fraction_clipped, 0.0) << "the case should clip some samples";
    const double h = 1e-6;
    double max_abs_grad = 0.0;
    for (int64_t k = 0; k < c.N * kA; ++k) {
      const double saved = c.logits[k];
      c.logits[k] = saved + h;
      const double up = RunRandom(c, nullptr, nullptr).loss;
      c.logits[k] = saved - h;
      const double down = RunRandom(c, nullptr, nullptr).loss;
      c.logits[k] = saved;
      EXPECT_NEAR(d_logits[k], (up - down) / (2.0 * h), 1e-7) << "seed " << seed << " logit " << k;
      max_abs_grad = std::max(max_abs_grad, std::abs(d_logits[k]));
    }
    for (int64_t i = 0; i < c.N; ++i) {
      const double saved = c.values[i];
      c.values[i] = saved + h;
      const double up = RunRandom(c, nullptr, nullptr).loss;
      c.values[i] = saved - h;
      const double down = RunRandom(c, nullptr, nullptr).loss;
      c.values[i] = saved;
      EXPECT_NEAR(d_values[i], (up - down) / (2.0 * h), 1e-7) << "seed " << seed << " value " << i;
    }
    EXPECT_GT(max_abs_grad, 1e-3);
  }
}

TEST(PpoLoss, ChunkedEvaluationEqualsWholeMinibatch) {
  const RandomCase c = MakeRandomCase(11);
  std::vector<double> d_logits(c.N * kA, 0.0), d_values(c.N, 0.0);
  const PpoLossStats whole = RunRandom(c, &d_logits, &d_values);

  const PpoAdvantageNorm norm = ppo_advantage_norm(c.advantages.data(), c.valids.data(), c.N);
  PpoLossSums sums;
  std::vector<double> c_logits(c.N * kA, 0.0), c_values(c.N, 0.0);
  for (int64_t r0 = 0, chunk = 1; r0 < c.N; r0 += chunk, chunk = chunk % 5 + 2) {
    const int64_t n = std::min(chunk, c.N - r0);
    ppo_loss_chunk_forward_backward<double>(
        sums, c_logits.data() + r0 * kA, c_values.data() + r0, c.logits.data() + r0 * kA,
        c.values.data() + r0, c.actions.data() + r0, c.old_log_probs.data() + r0,
        c.old_logits.data() + r0 * kA, c.old_values.data() + r0, c.advantages.data() + r0,
        c.returns.data() + r0, c.valids.data() + r0, norm, c.config, n, kA);
  }
  const PpoLossStats chunked = ppo_loss_stats(sums, norm, c.config);
  EXPECT_NEAR(chunked.loss, whole.loss, 1e-12);
  EXPECT_NEAR(chunked.policy_loss, whole.policy_loss, 1e-12);
  EXPECT_NEAR(chunked.value_loss, whole.value_loss, 1e-12);
  EXPECT_NEAR(chunked.kl_divergence, whole.kl_divergence, 1e-12);
  EXPECT_EQ(chunked.kl_divergence_max, whole.kl_divergence_max);
  EXPECT_EQ(chunked.ratio_min, whole.ratio_min);
  EXPECT_EQ(chunked.ratio_max, whole.ratio_max);
  EXPECT_EQ(chunked.fraction_clipped, whole.fraction_clipped);
  EXPECT_EQ(chunked.num_valid, whole.num_valid);
  for (size_t i = 0; i < d_logits.size(); ++i) EXPECT_EQ(c_logits[i], d_logits[i]) << i;
  for (size_t i = 0; i < d_values.size(); ++i) EXPECT_EQ(c_values[i], d_values[i]) << i;

  // Stats of a minibatch whose chunks did not cover every valid sample are refused.
  PpoLossSums partial;
  ppo_loss_chunk_forward_backward<double>(
      partial, nullptr, nullptr, c.logits.data(), c.values.data(), c.actions.data(),
      c.old_log_probs.data(), c.old_logits.data(), c.old_values.data(), c.advantages.data(),
      c.returns.data(), c.valids.data(), norm, c.config, 5, kA);
  EXPECT_ANY_THROW(ppo_loss_stats(partial, norm, c.config));
}

TEST(PpoLoss, FloatAgreesWithDouble) {
  const RandomCase c = MakeRandomCase(5);
  std::vector<double> d_logits(c.N * kA, 0.0), d_values(c.N, 0.0);
  const PpoLossStats sd = RunRandom(c, &d_logits, &d_values);
  auto f = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
  const auto logits = f(c.logits), old_logits = f(c.old_logits), old_lp = f(c.old_log_probs),
             adv = f(c.advantages), values = f(c.values), old_values = f(c.old_values),
             returns = f(c.returns);
  std::vector<float> fd_logits(c.N * kA, 0.0f), fd_values(c.N, 0.0f);
  const PpoLossStats sf = ppo_loss_forward_backward<float>(
      fd_logits.data(), fd_values.data(), logits.data(), values.data(), c.actions.data(),
      old_lp.data(), old_logits.data(), old_values.data(), adv.data(), returns.data(),
      c.valids.data(), c.config, c.N, kA);
  EXPECT_NEAR(sf.loss, sd.loss, 1e-5);
  EXPECT_NEAR(sf.kl_divergence, sd.kl_divergence, 1e-6);
  for (size_t i = 0; i < d_logits.size(); ++i) EXPECT_NEAR(fd_logits[i], d_logits[i], 1e-5);
  for (size_t i = 0; i < d_values.size(); ++i) EXPECT_NEAR(fd_values[i], d_values[i], 1e-5);
}

}  // namespace
}  // namespace srmt::learner

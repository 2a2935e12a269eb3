// End to end without a network: GAE + PPO loss + SGD on free logits learn a 5-armed bandit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "learner/core/gae.hpp"
#include "learner/core/lr_scheduler.hpp"
#include "learner/core/ppo_loss.hpp"

namespace srmt::learner {
namespace {

constexpr int kA = 5;

std::vector<double> Softmax(const std::vector<double>& z) {
  double m = z[0];
  for (double x : z) m = std::max(m, x);
  std::vector<double> p(z.size());
  double s = 0.0;
  for (size_t j = 0; j < z.size(); ++j) s += (p[j] = std::exp(z[j] - m));
  for (double& x : p) x /= s;
  return p;
}

TEST(PpoBandit, LearnsTheBestArmAndItsValue) {
  // One-step episodes; arm 2 pays 1, arm 4 pays 0.5, the others 0. Parameters: the logits
  // (shared by all samples) and a scalar value. The gradient signs of the whole chain
  // (GAE -> advantage normalisation -> surrogate -> d_logits) decide whether this learns.
  std::mt19937_64 rng(5);
  std::vector<double> theta(kA, 0.0);
  double value = 0.0;
  const int64_t n = 256;
  PpoLossConfig loss_config;  // SF/Table 1 coefficients
  LrSchedulerConfig lr_config;
  lr_config.learning_rate = 0.5;
  lr_config.lr_adaptive_max = 2.0;
  LrScheduler scheduler(lr_config);
  double last_kl = -1.0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const std::vector<double> p = Softmax(theta);
    std::discrete_distribution<int> pick(p.begin(), p.end());
    std::vector<int32_t> actions(n);
    std::vector<float> rewards(n), values(2 * n), adv(n), ret(n);
    std::vector<uint8_t> dones(n, 1), valids(n, 1);
    for (int64_t i = 0; i < n; ++i) {
      actions[i] = pick(rng);
      rewards[i] = actions[i] == 2 ? 1.0f : (actions[i] == 4 ? 0.5f : 0.0f);
      values[2 * i] = static_cast<float>(value);
      values[2 * i + 1] = 0.0f;  // bootstrap, cut by the done
    }
    compute_advantages_returns(adv.data(), ret.data(), rewards.data(), dones.data(), nullptr,
                               values.data(), valids.data(), AdvantagesConfig{0.9716, 0.95, false},
                               nullptr, n, 1);
    std::vector<double> logits(n * kA), old_logits(n * kA), old_lp(n), v(n, value), old_v(n, value),
        adv_d(adv.begin(), adv.end()), ret_d(ret.begin(), ret.end());
    for (int64_t i = 0; i < n; ++i) {
      for (int j = 0; j < kA; ++j) logits[i * kA + j] = old_logits[i * kA + j] = theta[j];
      old_lp[i] = std::log(p[actions[i]]);
    }
    scheduler.BeginTrainingIteration();
    // Two epochs on the same data: the second sees a moved policy (ratios != 1, KL > 0).
    for (int epoch = 0; epoch < 2; ++epoch) {
      std::vector<double> d_logits(n * kA, 0.0), d_values(n, 0.0);
      const PpoLossStats s = ppo_loss_forward_backward<double>(
          d_logits.data(), d_values.data(), logits.data(), v.data(), actions.data(), old_lp.data(),
          old_logits.data(), old_v.data(), adv_d.data(), ret_d.data(), nullptr, loss_config, n, kA);
      ASSERT_GE(s.kl_divergence, -1e-12);
      last_kl = s.kl_divergence;
      const double lr = scheduler.lr();
      for (int j = 0; j < kA; ++j) {
        double g = 0.0;
        for (int64_t i = 0; i < n; ++i) g += d_logits[i * kA + j];
        theta[j] -= lr * g;
      }
      double gv = 0.0;
      for (int64_t i = 0; i < n; ++i) gv += d_values[i];
      value -= lr * gv;
      for (int64_t i = 0; i < n; ++i) {
        for (int j = 0; j < kA; ++j) logits[i * kA + j] = theta[j];
        v[i] = value;
      }
      scheduler.AfterMinibatch(s.kl_divergence);
    }
    scheduler.AfterEpoch();
  }
  const std::vector<double> p = Softmax(theta);
  EXPECT_GT(p[2], 0.9) << "p = " << p[0] << " " << p[1] << " " << p[2] << " " << p[3] << " "
                       << p[4];
  EXPECT_GT(p[4], p[0]);  // the half-paying arm stays ahead of the empty ones
  EXPECT_NEAR(value, 1.0, 0.15);
  EXPECT_GE(last_kl, 0.0);
  EXPECT_GE(scheduler.lr(), lr_config.lr_adaptive_min);
  EXPECT_LE(scheduler.lr(), lr_config.lr_adaptive_max);
}

}  // namespace
}  // namespace srmt::learner

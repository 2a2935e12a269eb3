// GAE and value targets against hand-computed chunks (dones, invalid steps, bootstrap, normaliser).
#include "learner/core/gae.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "learner/core/running_mean_std.hpp"

namespace srmt::learner {
namespace {

TEST(GaeAdvantages, HandComputedDoneInTheMiddleAndBootstrap) {
  // gamma 0.9, lambda 0.5 (gamma*lambda = 0.45); one trajectory, done at t = 1.
  const std::vector<double> rewards = {1.0, 0.0, 2.0};
  const std::vector<uint8_t> dones = {0, 1, 0};
  const std::vector<double> values = {0.5, 1.0, 2.0, 3.0};  // 3.0: bootstrap after t = 2
  const std::vector<uint8_t> valids = {1, 1, 1, 1};
  std::vector<double> adv(3);
  gae_advantages<double>(adv.data(), rewards.data(), dones.data(), values.data(), valids.data(),
                         0.9, 0.5, 1, 3);
  // t=2: delta = (2 - 2) + 0.9 * 3 = 2.7; A = 2.7
  // t=1: done cuts the bootstrap: delta = 0 - 1 = -1; A = -1 (the sum is cut too)
  // t=0: delta = (1 - 0.5) + 0.9 * 1 = 1.4; A = 1.4 + 0.45 * (-1) = 0.95
  EXPECT_NEAR(adv[0], 0.95, 1e-12);
  EXPECT_NEAR(adv[1], -1.0, 1e-12);
  EXPECT_NEAR(adv[2], 2.7, 1e-12);
}

TEST(GaeAdvantages, InvalidStepsAreNotDiscountedAndDoNotBootstrap) {
  // Two trajectories; the second has its last step invalid (valid_T copies valid_{T-1}).
  const std::vector<double> rewards = {1.0, 0.0, 2.0, 1.0, 1.0, 1.0};
  const std::vector<uint8_t> dones = {0, 1, 0, 0, 0, 0};
  const std::vector<double> values = {0.5, 1.0, 2.0, 3.0, 1.0, 1.0, 1.0, 1.0};
  const std::vector<uint8_t> valids = {1, 1, 1, 1, 1, 1, 0, 0};
  std::vector<double> adv(6);
  gae_advantages<double>(adv.data(), rewards.data(), dones.data(), values.data(), valids.data(),
                         0.9, 0.5, 2, 3);
  EXPECT_NEAR(adv[0], 0.95, 1e-12);  // first trajectory as above
  // t=2 invalid: delta = 0 + 0.9 * 1 * valid_3(0) = 0; A = 0
  // t=1: delta = (1 - 1) + 0.9 * 1 * valid_2(0) = 0; A = 0 + 0.45 * 0 = 0
  // t=0: delta = (1 - 1) + 0.9 * 1 = 0.9; A = 0.9
  EXPECT_NEAR(adv[3], 0.9, 1e-12);
  EXPECT_NEAR(adv[4], 0.0, 1e-12);
  EXPECT_NEAR(adv[5], 0.0, 1e-12);
}

TEST(GaeAdvantages, LambdaOneIsDiscountedReturnMinusValue) {
  // With lambda = 1 and no dones, A_t + V_t is the bootstrapped discounted return.
  const double gamma = 0.97;
  const std::vector<double> rewards = {0.1, -0.2, 0.3, 0.4};
  const std::vector<uint8_t> dones = {0, 0, 0, 0};
  const std::vector<double> values = {0.7, -0.1, 0.25, 1.5, 2.0};
  const std::vector<uint8_t> valids(5, 1);
  std::vector<double> adv(4);
  gae_advantages<double>(adv.data(), rewards.data(), dones.data(), values.data(), valids.data(),
                         gamma, 1.0, 1, 4);
  double ret = values[4];
  for (int t = 3; t >= 0; --t) {
    ret = rewards[t] + gamma * ret;
    EXPECT_NEAR(adv[t] + values[t], ret, 1e-12) << t;
  }
}

TEST(ComputeAdvantagesReturns, HandComputedWithoutNormaliser) {
  const std::vector<float> rewards = {1.0f, 0.0f, 2.0f};
  const std::vector<uint8_t> dones = {0, 1, 0};
  const std::vector<float> values = {0.5f, 1.0f, 2.0f, 3.0f};
  const std::vector<uint8_t> valids = {1, 1, 1};
  std::vector<float> adv(3), ret(3);
  AdvantagesConfig cfg{0.9, 0.5, false};
  compute_advantages_returns(adv.data(), ret.data(), rewards.data(), dones.data(), nullptr,
                             values.data(), valids.data(), cfg, nullptr, 1, 3);
  EXPECT_NEAR(adv[0], 0.95f, 1e-6);
  EXPECT_NEAR(ret[0], 1.45f, 1e-6);
  EXPECT_NEAR(ret[1], 0.0f, 1e-6);
  EXPECT_NEAR(ret[2], 4.7f, 1e-6);
}

TEST(ComputeAdvantagesReturns, ValueBootstrapOnlyOnTimeOutThatEndsTheEpisode) {
  const std::vector<float> rewards = {1.0f, 0.0f, 2.0f};
  const std::vector<uint8_t> dones = {0, 1, 0};
  const std::vector<uint8_t> time_outs = {1, 1, 1};  // only t=1 is also done
  const std::vector<float> values = {0.5f, 1.0f, 2.0f, 3.0f};
  const std::vector<uint8_t> valids = {1, 1, 1};
  std::vector<float> adv(3), ret(3);
  AdvantagesConfig cfg{0.9, 0.5, true};
  compute_advantages_returns(adv.data(), ret.data(), rewards.data(), dones.data(), time_outs.data(),
                             values.data(), valids.data(), cfg, nullptr, 1, 3);
  // r_1 becomes 0 + 0.9 * V_1 = 0.9: delta_1 = 0.9 - 1 = -0.1; A_0 = 1.4 + 0.45 * (-0.1)
  EXPECT_NEAR(adv[2], 2.7f, 1e-6);
  EXPECT_NEAR(adv[1], -0.1f, 1e-6);
  EXPECT_NEAR(adv[0], 1.355f, 1e-6);
}

TEST(ComputeAdvantagesReturns, DenormalisesValuesThenNormalisesReturns) {
  RunningMeanStd norm;
  norm.set_state({1.0, 3.0, 10.0});
  const std::vector<float> rewards = {1.0f, 0.0f, 2.0f, 0.5f, 0.5f, 0.5f};
  const std::vector<uint8_t> dones = {0, 1, 0, 0, 0, 1};
  const std::vector<float> values = {0.5f, 1.0f, 2.0f, 3.0f, -0.2f, 0.1f, 6.0f, 0.4f};
  const std::vector<uint8_t> valids = {1, 1, 1, 1, 1, 0};
  std::vector<float> adv(6), ret(6);
  AdvantagesConfig cfg{0.9, 0.5, false};
  RunningMeanStd updated = norm;
  compute_advantages_returns(adv.data(), ret.data(), rewards.data(), dones.data(), nullptr,
                             values.data(), valids.data(), cfg, &updated, 2, 3);

  // By hand: sigma = sqrt(3 + 1e-5); V' = clamp(V, -5, 5) * sigma + 1 (6.0 clamps to 5).
  const double sigma = std::sqrt(3.0 + 1e-5);
  std::vector<double> v(8);
  for (int i = 0; i < 8; ++i) v[i] = std::clamp<double>(values[i], -5.0, 5.0) * sigma + 1.0;
  const std::vector<uint8_t> valids_ext = {1, 1, 1, 1, 1, 1, 0, 0};  // valid_T := valid_{T-1}
  std::vector<double> expected_adv(6), expected_ret(6);
  for (int k = 0; k < 2; ++k) {
    double a = 0.0;
    for (int t = 2; t >= 0; --t) {
      const int i = k * 3 + t, j = k * 4 + t;
      const double nd = dones[i] ? 0.0 : 1.0;
      const double delta =
          (rewards[i] - v[j]) * valids_ext[j] + nd * 0.9 * v[j + 1] * valids_ext[j + 1];
      a = delta + (valids_ext[j] ? 0.45 : 1.0) * nd * a;
      expected_adv[i] = a;
      expected_ret[i] = a + valids_ext[j] * v[j];
    }
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(adv[i], expected_adv[i], 1e-4) << i;
  // The normaliser saw all six returns (valid or not), then normalised them.
  double mean = 0.0;
  for (double r : expected_ret) mean += r;
  mean /= 6.0;
  double var = 0.0;
  for (double r : expected_ret) var += (r - mean) * (r - mean);
  var /= 5.0;
  const double delta = mean - 1.0, tot = 16.0;
  const double new_mean = 1.0 + delta * 6.0 / tot;
  const double new_var = (3.0 * 10.0 + var * 6.0 + delta * delta * 10.0 * 6.0 / tot) / tot;
  EXPECT_NEAR(updated.state().mean, new_mean, 1e-5);
  EXPECT_NEAR(updated.state().var, new_var, 1e-5);
  EXPECT_DOUBLE_EQ(updated.state().count, 16.0);
  for (int i = 0; i < 6; ++i) {
    const double expected =
        std::clamp((expected_ret[i] - new_mean) / std::sqrt(new_var + 1e-5), -5.0, 5.0);
    EXPECT_NEAR(ret[i], expected, 1e-4) << i;
  }
}

}  // namespace
}  // namespace srmt::learner

// Categorical sampling matches softmax frequencies; log-probs and argmax are exact.
#include "common/model/action_sampling.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace srmt::model {
namespace {

TEST(ActionSampling, FrequenciesFollowSoftmax) {
  const std::array<float, 5> logits = {0.0f, 1.0f, -1.0f, 2.0f, 0.5f};
  double z = 0.0;
  for (float l : logits) z += std::exp(double(l));
  util::Rng rng(7);
  std::array<int, 5> counts{};
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const SampledAction s = SampleAction(logits.data(), 5, rng);
    ASSERT_GE(s.action, 0);
    ASSERT_LT(s.action, 5);
    EXPECT_NEAR(s.log_prob, logits[s.action] - std::log(z), 1e-5);
    ++counts[s.action];
  }
  for (int a = 0; a < 5; ++a) {
    const double p = std::exp(double(logits[a])) / z;
    EXPECT_NEAR(counts[a] / double(n), p, 4.0 * std::sqrt(p * (1 - p) / n)) << "action " << a;
  }
}

TEST(ActionSampling, GreedyTakesTheLowestArgmax) {
  const std::array<float, 5> logits = {0.0f, 3.0f, 3.0f, -1.0f, 2.0f};
  const SampledAction s = GreedyAction(logits.data(), 5);
  EXPECT_EQ(s.action, 1);
  double z = 0.0;
  for (float l : logits) z += std::exp(double(l));
  EXPECT_NEAR(s.log_prob, 3.0 - std::log(z), 1e-6);
}

TEST(ActionSampling, SameSeedSameActions) {
  const std::array<float, 5> logits = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f};
  util::Rng a(3), b(3), c(4);
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const int x = SampleAction(logits.data(), 5, a).action;
    EXPECT_EQ(x, SampleAction(logits.data(), 5, b).action);
    differ += x != SampleAction(logits.data(), 5, c).action;
  }
  EXPECT_GT(differ, 0);
}

}  // namespace
}  // namespace srmt::model

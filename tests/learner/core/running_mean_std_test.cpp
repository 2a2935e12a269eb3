// The returns normaliser against a direct mean/variance of everything it has seen.
#include "learner/core/running_mean_std.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace srmt::learner {
namespace {

TEST(RunningMeanStd, StartsAsSampleFactory) {
  RunningMeanStd rms;
  EXPECT_EQ(rms.state().mean, 0.0);
  EXPECT_EQ(rms.state().var, 1.0);
  EXPECT_EQ(rms.state().count, 1.0);
  EXPECT_EQ(rms.epsilon(), 1e-5);
  EXPECT_EQ(rms.clip(), 5.0);
}

TEST(RunningMeanStd, MatchesDirectComputationOverBatches) {
  // SF merges unbiased batch variances into a prior of (count 1, mean 0, var 1), so directly:
  //   mean = sum(x) / (1 + n)
  //   var  = (1 + mu^2 + sum_b [n_b * var_b + n_b * (mean_b - mu)^2]) / (1 + n)
  std::mt19937 rng(7);
  std::normal_distribution<float> dist(3.0f, 2.0f);
  RunningMeanStd rms;
  std::vector<std::vector<float>> batches;
  for (int b = 0; b < 5; ++b) {
    std::vector<float> x(10 + 7 * b);
    for (float& v : x) v = dist(rng);
    rms.Update(x.data(), static_cast<int64_t>(x.size()));
    batches.push_back(x);
  }
  double total = 0.0, n = 0.0;
  for (const auto& x : batches) {
    for (float v : x) total += v;
    n += static_cast<double>(x.size());
  }
  const double mu = total / (1.0 + n);
  double m2 = 1.0 + mu * mu;
  for (const auto& x : batches) {
    double mb = 0.0;
    for (float v : x) mb += v;
    mb /= static_cast<double>(x.size());
    double vb = 0.0;
    for (float v : x) vb += (v - mb) * (v - mb);
    vb /= static_cast<double>(x.size() - 1);
    m2 += static_cast<double>(x.size()) * (vb + (mb - mu) * (mb - mu));
  }
  EXPECT_NEAR(rms.state().mean, mu, 1e-9);
  EXPECT_NEAR(rms.state().var, m2 / (1.0 + n), 1e-9);
  EXPECT_EQ(rms.state().count, 1.0 + n);
}

TEST(RunningMeanStd, NormaliseClipsAndDenormaliseInverts) {
  RunningMeanStd rms;
  rms.set_state({2.0, 4.0, 100.0});
  const double sigma = std::sqrt(4.0 + 1e-5);
  std::vector<float> x = {2.0f, 4.0f, 100.0f, -100.0f};
  rms.Normalize(x.data(), 4);
  EXPECT_NEAR(x[0], 0.0f, 1e-6);
  EXPECT_NEAR(x[1], 2.0 / sigma, 1e-6);
  EXPECT_EQ(x[2], 5.0f);   // clipped
  EXPECT_EQ(x[3], -5.0f);  // clipped
  std::vector<float> y = {0.5f, -1.0f, 7.0f};
  rms.Denormalize(y.data(), 3);
  EXPECT_NEAR(y[0], 0.5 * sigma + 2.0, 1e-5);
  EXPECT_NEAR(y[1], -sigma + 2.0, 1e-5);
  EXPECT_NEAR(y[2], 5.0 * sigma + 2.0, 1e-5);  // clamped to 5 before scaling, as SF
  std::vector<float> z = {1.25f};
  rms.Normalize(z.data(), 1);
  rms.Denormalize(z.data(), 1);
  EXPECT_NEAR(z[0], 1.25f, 1e-5);
}

TEST(RunningMeanStd, StateRoundTripsThroughJson) {
  RunningMeanStd rms;
  std::vector<float> x = {0.1f, 0.7f, -0.3f, 1.9f};
  rms.Update(x.data(), 4);
  const std::string text = rms.ToJson().dump();
  RunningMeanStd loaded;
  loaded.LoadJson(nlohmann::json::parse(text));
  EXPECT_EQ(loaded.state().mean, rms.state().mean);
  EXPECT_EQ(loaded.state().var, rms.state().var);
  EXPECT_EQ(loaded.state().count, rms.state().count);
}

TEST(RunningMeanStd, RejectsMalformedState) {
  RunningMeanStd rms;
  EXPECT_THROW(rms.LoadJson(nlohmann::json{{"mean", 0.0}, {"var", 1.0}}), std::invalid_argument);
  EXPECT_THROW(rms.LoadJson(nlohmann::json{{"mean", 0.0}, {"var", -1.0}, {"count", 2.0}}),
               std::invalid_argument);
  EXPECT_THROW(rms.LoadJson(nlohmann::json{{"mean", "x"}, {"var", 1.0}, {"count", 2.0}}),
               std::invalid_argument);
}

TEST(RunningMeanStd, UpdateNeedsTwoSamples) {
  RunningMeanStd rms;
  float x = 1.0f;
  EXPECT_ANY_THROW(rms.Update(&x, 1));
}

}  // namespace
}  // namespace srmt::learner

// Confidence intervals against hand-computed values.
#include "env_server/eval/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace srmt::env {
namespace {

TEST(Stats, MeanAndTInterval) {
  // mean 2.5, sample sd sqrt(5/3), n = 4, t(3) = 3.182: ci = 3.182 * 1.29099 / 2 = 2.05397.
  const std::vector<double> v = {1, 2, 3, 4};
  const MeanCi m = MeanWithCi(v);
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.ci95, 2.05397, 1e-4);
}

TEST(Stats, ConstantSamplesHaveZeroWidth) {
  const std::vector<double> v(10, 0.75);
  const MeanCi m = MeanWithCi(v);
  EXPECT_DOUBLE_EQ(m.mean, 0.75);
  EXPECT_DOUBLE_EQ(m.ci95, 0.0);
}

TEST(Stats, SingleAndEmpty) {
  EXPECT_DOUBLE_EQ(MeanWithCi(std::vector<double>{3.0}).ci95, 0.0);
  EXPECT_EQ(MeanWithCi(std::vector<double>{}).n, 0);
}

TEST(Stats, TQuantiles) {
  EXPECT_NEAR(StudentT95(1), 12.706, 1e-9);
  EXPECT_NEAR(StudentT95(9), 2.262, 1e-9);
  EXPECT_NEAR(StudentT95(1000), 1.960, 1e-9);
  EXPECT_GT(StudentT95(31), StudentT95(100));
}

TEST(Stats, PairedDifferenceIsTheIntervalOfTheDifferences) {
  const std::vector<double> a = {1.0, 2.0, 4.0, 7.0};
  const std::vector<double> b = {0.5, 2.5, 3.0, 6.0};
  // Differences 0.5, -0.5, 1, 1: mean 0.5, sd sqrt(0.5), t(3) = 3.182.
  const MeanCi d = PairedDifference(a, b);
  EXPECT_EQ(d.n, 4);
  EXPECT_DOUBLE_EQ(d.mean, 0.5);
  EXPECT_NEAR(d.ci95, 3.182 * std::sqrt(0.5) / 2.0, 1e-12);
}

TEST(Stats, PearsonOfLinearNoisyAndConstantData) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  const std::vector<double> up = {3, 5, 7, 9, 11};
  const std::vector<double> down = {-1, -2, -3, -4, -5};
  EXPECT_NEAR(Pearson(x, up), 1.0, 1e-12);
  EXPECT_NEAR(Pearson(x, down), -1.0, 1e-12);
  // numpy.corrcoef([1,2,3,4,5], [2,1,4,3,5])[0,1] = 0.8
  EXPECT_NEAR(Pearson(x, std::vector<double>{2, 1, 4, 3, 5}), 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(Pearson(x, std::vector<double>(5, 2.0))));
  EXPECT_TRUE(std::isnan(Pearson(std::vector<double>{1}, std::vector<double>{1})));
}

TEST(Stats, WilsonIntervalMatchesTheScoreFormula) {
  // Wilson 95% (z = 1.95996): 9 of 10 -> [0.5958, 0.9821], 5 of 10 -> [0.2366, 0.7634].
  const Interval a = Wilson95(9, 10);
  EXPECT_NEAR(a.lo, 0.59585, 1e-4);
  EXPECT_NEAR(a.hi, 0.98212, 1e-4);
  const Interval b = Wilson95(5, 10);
  EXPECT_NEAR(b.lo, 0.23659, 1e-4);
  EXPECT_NEAR(b.hi, 0.76341, 1e-4);
  // The ends are exact and the interval never leaves [0, 1].
  EXPECT_EQ(Wilson95(0, 10).lo, 0.0);
  EXPECT_NEAR(Wilson95(0, 10).hi, 0.27753, 1e-4);
  EXPECT_EQ(Wilson95(3, 3).hi, 1.0);
  EXPECT_GT(Wilson95(3, 3).lo, 0.0);
  EXPECT_EQ(Wilson95(0, 0).lo, 0.0);
  EXPECT_EQ(Wilson95(0, 0).hi, 1.0);
  EXPECT_THROW(Wilson95(4, 3), std::invalid_argument);
  EXPECT_THROW(Wilson95(-1, 3), std::invalid_argument);
}

TEST(Stats, CountSuccessesCountsAtOrAboveTheThresholdAndNotNan) {
  const std::vector<double> csr = {1.0, 0.95, 0.949, 0.0, std::nan("")};
  const SuccessCount c = CountSuccesses(csr, 0.95);
  EXPECT_EQ(c.k, 2);
  EXPECT_EQ(c.n, 5);
  EXPECT_DOUBLE_EQ(c.ci.lo, Wilson95(2, 5).lo);
  EXPECT_DOUBLE_EQ(c.ci.hi, Wilson95(2, 5).hi);
}

TEST(Stats, BootstrapIntervalStaysWithinTheSamplesAndRepeats) {
  // Three seeds of a [0, 1] metric, where the t-interval runs to [-2.2, 3.5].
  const std::vector<double> v = {1.0, 1.0, 0.0};
  const MeanInterval m = BootstrapMean95(v);
  EXPECT_NEAR(m.mean, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(m.n, 3);
  EXPECT_GE(m.ci.lo, 0.0);
  EXPECT_LE(m.ci.hi, 1.0);
  EXPECT_LT(m.ci.lo, m.mean);
  // 8/27 of the resamples are all ones and 1/27 all zeros, both beyond 2.5%: [0, 1].
  EXPECT_EQ(m.ci.lo, 0.0);
  EXPECT_EQ(m.ci.hi, 1.0);
  const MeanInterval again = BootstrapMean95(v);
  EXPECT_EQ(again.ci.lo, m.ci.lo);
  EXPECT_EQ(again.ci.hi, m.ci.hi);
  // A constant sample has a point interval; one sample is its own interval; none is NaN.
  const std::vector<double> c = {0.5, 0.5, 0.5, 0.5};
  EXPECT_EQ(BootstrapMean95(c).ci.lo, 0.5);
  EXPECT_EQ(BootstrapMean95(c).ci.hi, 0.5);
  const std::vector<double> one = {0.25};
  EXPECT_EQ(BootstrapMean95(one).ci.lo, 0.25);
  EXPECT_EQ(BootstrapMean95(one).ci.hi, 0.25);
  EXPECT_TRUE(std::isnan(BootstrapMean95(std::vector<double>{}).mean));
  // Many samples: close to the normal interval mean +- 1.96 sd / sqrt(n).
  std::vector<double> many;
  for (int i = 0; i < 400; ++i) many.push_back(double(i % 2));
  const MeanInterval w = BootstrapMean95(many);
  const double half = 1.96 * 0.5 / std::sqrt(400.0);
  EXPECT_NEAR(w.ci.lo, 0.5 - half, 0.01);
  EXPECT_NEAR(w.ci.hi, 0.5 + half, 0.01);
}

}  // namespace
}  // namespace srmt::env

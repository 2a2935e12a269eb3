// Confidence intervals against hand-computed values.
#include "env_server/eval/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace
}  // namespace srmt::env

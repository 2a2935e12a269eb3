// Confidence intervals against hand-computed values.
#include "env_server/eval/stats.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace srmt::env

// Finite-difference gradient checking in double precision, shared by the nn and srmt tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace srmt::testing {

inline std::vector<double> RandomVector(int64_t n, std::mt19937_64& rng, double scale = 1.0) {
  std::normal_distribution<double> nd(0.0, scale);
  std::vector<double> v(n);
  for (double& x : v) x = nd(rng);
  return v;
}

// Checks analytic[i] against the central difference of loss() in x[i] (x is perturbed in
// place and restored). At most max_checks entries, spread evenly, are tested.
inline void ExpectGradClose(const std::string& what, const std::function<double()>& loss,
                            std::vector<double>& x, const std::vector<double>& analytic,
                            double tol = 1e-6, int64_t max_checks = 200, double h = 1e-6) {
  ASSERT_EQ(x.size(), analytic.size()) << what;
  const int64_t n = static_cast<int64_t>(x.size());
  const int64_t step = std::max<int64_t>(1, n / max_checks);
  double max_err = 0;
  for (int64_t i = 0; i < n; i += step) {
    const double orig = x[i];
    x[i] = orig + h;
    const double lp = loss();
    x[i] = orig - h;
    const double lm = loss();
    x[i] = orig;
    const double num = (lp - lm) / (2 * h);
    const double err = std::abs(num - analytic[i]) / std::max(1.0, std::abs(num));
    max_err = std::max(max_err, err);
    EXPECT_LE(err, tol) << what << "[" << i << "]: numeric " << num << " analytic " << analytic[i];
    if (err > tol) return;
  }
}

inline double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace srmt::testing

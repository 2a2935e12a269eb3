// Confidence intervals: Student t, Wilson, percentile bootstrap.
#include "env_server/eval/stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace srmt::env {

double StudentT95(int dof) {
  // Exact table for small samples; the normal quantile beyond.
  static const double kTable[] = {0.0,   12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                                  2.306, 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                                  2.120, 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                                  2.064, 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 0) return 0.0;
  if (dof <= 30) return kTable[dof];
  if (dof <= 60) return 2.042 + (2.000 - 2.042) * (dof - 30) / 30.0;
  if (dof <= 120) return 2.000 + (1.980 - 2.000) * (dof - 60) / 60.0;
  return 1.960;
}

MeanCi MeanWithCi(std::span<const double> samples) {
  MeanCi out;
  out.n = int(samples.size());
  if (samples.empty()) return out;
  double sum = 0.0;
  for (double v : samples) sum += v;
  out.mean = sum / double(samples.size());
  if (samples.size() < 2) return out;
  double ss = 0.0;
  for (double v : samples) ss += (v - out.mean) * (v - out.mean);
  const double sd = std::sqrt(ss / double(samples.size() - 1));
  out.ci95 = StudentT95(out.n - 1) * sd / std::sqrt(double(samples.size()));
  return out;
}

MeanCi PairedDifference(std::span<const double> a, std::span<const double> b) {
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return MeanWithCi(d);
}

Interval Wilson95(int k, int n) {
  if (n < 0 || k < 0 || k > n) {
    throw std::invalid_argument(fmt::format("Wilson95: {} successes of {} trials", k, n));
  }
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959963984540054, z2 = z * z, nn = double(n), p = double(k) / nn;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // The exact ends at k = 0 and k = n (rounding would leave 1e-17 instead of 0).
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

SuccessCount CountSuccesses(std::span<const double> samples, double threshold) {
  SuccessCount out;
  out.n = int(samples.size());
  for (double v : samples) out.k += v >= threshold ? 1 : 0;  // NaN >= t is false
  out.ci = Wilson95(out.k, out.n);
  return out;
}

MeanInterval BootstrapMean95(std::span<const double> samples, int resamples, uint64_t seed) {
  MeanInterval out;
  out.n = int(samples.size());
  if (samples.empty()) {
    out.mean = std::nan("");
    out.ci = {std::nan(""), std::nan("")};
    return out;
  }
  if (resamples < 1) throw std::invalid_argument("BootstrapMean95: resamples must be >= 1");
  double sum = 0.0;
  for (double v : samples) sum += v;
  out.mean = sum / double(samples.size());
  if (samples.size() == 1) {
    out.ci = {samples[0], samples[0]};
    return out;
  }
  // Indices by modulo of the raw engine output: the same on every standard library (the
  // distributions' algorithms are not specified); the bias is below 2^-50 for any sane n.
  std::mt19937_64 rng(seed);
  std::vector<double> means(static_cast<size_t>(resamples));
  const uint64_t n = samples.size();
  for (double& m : means) {
    double s = 0.0;
    for (uint64_t i = 0; i < n; ++i) s += samples[size_t(rng() % n)];
    m = s / double(n);
  }
  std::sort(means.begin(), means.end());
  // The 2.5% and 97.5% order statistics (nearest rank).
  const auto at = [&](double q) {
    const double r = std::ceil(q * double(resamples)) - 1.0;
    return means[size_t(std::clamp(r, 0.0, double(resamples - 1)))];
  };
  out.ci = {at(0.025), at(0.975)};
  return out;
}

double Pearson(std::span<const double> x, std::span<const double> y) {
  const size_t n = x.size();
  if (n < 2 || y.size() != n) return std::nan("");
  double mx = 0.0, my = 0.0;
  for (size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= double(n);
  my /= double(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx <= 0.0 || syy <= 0.0) return std::nan("");
  return sxy / std::sqrt(sxx * syy);
}

}  // namespace srmt::env

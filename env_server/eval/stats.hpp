// The project's statistics, one home for every table (srmt_eval, the LMAPF suite, the learning
// tests, and through srmt_fleet.stats the Python summaries):
// - a metric's mean with its 95% Student-t interval (as POGEMA's toolbox), for many samples;
// - for success over seeds, "k of n" with the 95% Wilson score interval, which stays in [0, 1];
// - for the mean of a bounded metric over few seeds, a percentile-bootstrap 95% interval, which
//   stays within the samples' range (a t-interval over 3 seeds of CSR reads 0.5 +- 6.4);
// - paired differences with their t-interval.
#pragma once

#include <cstdint>
#include <span>

namespace srmt::env {

struct MeanCi {
  double mean = 0.0;
  double ci95 = 0.0;  // half-width: the interval is mean +- ci95
  int n = 0;
};

MeanCi MeanWithCi(std::span<const double> samples);

// Two-sided 95% quantile of Student's t with `dof` degrees of freedom.
double StudentT95(int dof);

// Mean of the paired differences a[i] - b[i] with its 95% t-interval (a and b of equal size).
MeanCi PairedDifference(std::span<const double> a, std::span<const double> b);

// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

// The 95% Wilson score interval of a success rate k / n (0 <= k <= n); it lies in [0, 1].
// n = 0 says nothing: [0, 1].
Interval Wilson95(int k, int n);

// "k of n": how many samples reach `threshold` (NaNs count as failures), with the Wilson
// interval of k / n.
struct SuccessCount {
  int k = 0;
  int n = 0;
  Interval ci;
};
SuccessCount CountSuccesses(std::span<const double> samples, double threshold);

// The mean with its 95% percentile-bootstrap interval: `resamples` resamples with replacement,
// drawn from mt19937_64(seed), so the same samples always give the same interval on every
// machine. The interval lies within [min, max] of the samples. With one sample it is that
// sample; with none, n = 0 and the mean is NaN.
struct MeanInterval {
  double mean = 0.0;
  Interval ci;
  int n = 0;
};
MeanInterval BootstrapMean95(std::span<const double> samples, int resamples = 10000,
                             uint64_t seed = 20261225);

// Pearson's correlation of x and y (equal sizes); NaN when fewer than 2 pairs or a constant.
double Pearson(std::span<const double> x, std::span<const double> y);

}  // namespace srmt::env

// Mean and 95% confidence interval of a metric over seeds (Student t, as POGEMA's toolbox).
#pragma once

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

// Pearson's correlation of x and y (equal sizes); NaN when fewer than 2 pairs or a constant.
double Pearson(std::span<const double> x, std::span<const double> y);

}  // namespace srmt::env

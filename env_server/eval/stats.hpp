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

}  // namespace srmt::env

// t-based confidence intervals.
#include "env_server/eval/stats.hpp"

#include <cmath>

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

}  // namespace srmt::env

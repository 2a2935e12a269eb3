// Categorical sampling and argmax over action logits.
#include "common/model/action_sampling.hpp"

#include <algorithm>
#include <cmath>

#include "common/util/check.hpp"

namespace srmt::model {
namespace {

// log-sum-exp with the max subtracted, in double.
double LogSumExp(const float* logits, int n, double max_logit) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += std::exp(double(logits[i]) - max_logit);
  return max_logit + std::log(s);
}

}  // namespace

SampledAction SampleAction(const float* logits, int num_actions, util::Rng& rng) {
  SRMT_CHECK_GE(num_actions, 1);
  const double max_logit = *std::max_element(logits, logits + num_actions);
  const double lse = LogSumExp(logits, num_actions, max_logit);
  const double u = double(rng.Next() >> 11) * 0x1.0p-53;  // [0, 1)
  double cdf = 0.0;
  int a = num_actions - 1;
  for (int i = 0; i < num_actions; ++i) {
    cdf += std::exp(double(logits[i]) - lse);
    if (u < cdf) {
      a = i;
      break;
    }
  }
  return {a, float(double(logits[a]) - lse)};
}

SampledAction GreedyAction(const float* logits, int num_actions) {
  SRMT_CHECK_GE(num_actions, 1);
  const int a = int(std::max_element(logits, logits + num_actions) - logits);
  const double lse = LogSumExp(logits, num_actions, logits[a]);
  return {a, float(double(logits[a]) - lse)};
}

}  // namespace srmt::model

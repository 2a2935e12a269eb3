// Policy-lag filter: invalidate samples whose weights version is too old (Sample Factory's rule).
#include "learner/core/policy_lag.hpp"

#include <algorithm>

#include "common/util/check.hpp"

namespace srmt::learner {

int64_t filter_policy_lag(uint8_t* valids, const int64_t* policy_versions, int64_t current_version,
                          int64_t max_policy_lag, int64_t N, PolicyLagStats* stats) {
  SRMT_CHECK_GE(max_policy_lag, int64_t(1));
  SRMT_CHECK_GE(N, int64_t(0));
  int64_t dropped = 0, from_future = 0;
  int64_t diff_min = 0, diff_max = 0;
  double diff_sum = 0.0;
  for (int64_t i = 0; i < N; ++i) {
    const int64_t diff = current_version - policy_versions[i];
    diff_min = i == 0 ? diff : std::min(diff_min, diff);
    diff_max = i == 0 ? diff : std::max(diff_max, diff);
    diff_sum += static_cast<double>(diff);
    if (diff < 0) ++from_future;
    if (diff >= max_policy_lag && valids[i]) {
      valids[i] = 0;
      ++dropped;
    }
  }
  if (stats != nullptr) {
    stats->num_samples = N;
    stats->num_dropped = dropped;
    stats->num_from_future = from_future;
    stats->version_diff_min = diff_min;
    stats->version_diff_max = diff_max;
    stats->version_diff_avg = N > 0 ? diff_sum / static_cast<double>(N) : 0.0;
  }
  return dropped;
}

}  // namespace srmt::learner

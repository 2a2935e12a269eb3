// Policy-lag filter: invalidate samples whose weights version is too old (Sample Factory's rule).
#pragma once

#include <cstdint>

namespace srmt::learner {

struct PolicyLagStats {
  int64_t num_samples = 0;       // samples looked at
  int64_t num_dropped = 0;       // valid samples this filter invalidated
  int64_t num_from_future = 0;   // version newer than the learner's (kept, as SF; a resume sign)
  int64_t version_diff_min = 0;  // over all samples looked at
  int64_t version_diff_max = 0;
  double version_diff_avg = 0.0;
};

// SF Learner._prepare_batch: a sample stays valid only if
//   current_version - policy_version < max_policy_lag,
// so a lag equal to max_policy_lag is already dropped (max_policy_lag = 1 keeps only samples
// of the current weights). valids is ANDed in place; samples already invalid stay invalid and
// are not counted as dropped. Returns the number dropped; fills stats when not nullptr.
int64_t filter_policy_lag(uint8_t* valids,                 // (N) in/out
                          const int64_t* policy_versions,  // (N)
                          int64_t current_version, int64_t max_policy_lag, int64_t N,
                          PolicyLagStats* stats);

}  // namespace srmt::learner

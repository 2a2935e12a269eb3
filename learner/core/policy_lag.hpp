// The policy-lag rule: when a sample is too old to train on (Sample Factory's rule).
#pragma once

#include <cstdint>

namespace srmt::learner {

// SF Learner._prepare_batch: a sample of weights `policy_version` stays valid only while
//   current_version - policy_version < max_policy_lag,
// so a lag equal to max_policy_lag is already too stale (max_policy_lag = 1 keeps only samples
// of the current weights); a version from the future is kept (as SF; a resume sign). Throws
// util::CheckError when max_policy_lag < 1.
bool TooStale(int64_t current_version, int64_t policy_version, int64_t max_policy_lag);

}  // namespace srmt::learner

// TooStale.
#include "learner/core/policy_lag.hpp"

#include "common/util/check.hpp"

namespace srmt::learner {

bool TooStale(int64_t current_version, int64_t policy_version, int64_t max_policy_lag) {
  SRMT_CHECK_GE(max_policy_lag, int64_t(1));
  return current_version - policy_version >= max_policy_lag;
}

}  // namespace srmt::learner

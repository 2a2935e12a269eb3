// Split of one training iteration's experience into SGD minibatches (Sample Factory's).
#include "learner/core/minibatches.hpp"

#include <algorithm>
#include <numeric>

#include "common/util/check.hpp"

namespace srmt::learner {

std::vector<std::vector<int64_t>> make_minibatches(int64_t experience_size, int64_t batch_size,
                                                   int64_t recurrence, bool shuffle,
                                                   std::mt19937_64& rng) {
  SRMT_CHECK_GT(batch_size, int64_t(0));
  SRMT_CHECK_GT(recurrence, int64_t(0));
  SRMT_CHECK_GE(experience_size, batch_size);
  SRMT_CHECK_EQ(experience_size % batch_size, int64_t(0));
  SRMT_CHECK_EQ(experience_size % recurrence, int64_t(0));
  std::vector<int64_t> order(static_cast<size_t>(experience_size));
  if (!shuffle) {
    std::iota(order.begin(), order.end(), int64_t(0));
  } else {
    std::vector<int64_t> blocks(static_cast<size_t>(experience_size / recurrence));
    std::iota(blocks.begin(), blocks.end(), int64_t(0));
    std::shuffle(blocks.begin(), blocks.end(), rng);
    size_t k = 0;
    for (int64_t b : blocks) {
      for (int64_t j = 0; j < recurrence; ++j) order[k++] = b * recurrence + j;
    }
  }
  const int64_t num_minibatches = experience_size / batch_size;
  std::vector<std::vector<int64_t>> minibatches(static_cast<size_t>(num_minibatches));
  for (int64_t m = 0; m < num_minibatches; ++m) {
    minibatches[m].assign(order.begin() + m * batch_size, order.begin() + (m + 1) * batch_size);
  }
  return minibatches;
}

}  // namespace srmt::learner

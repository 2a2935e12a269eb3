// Actions from policy logits: a categorical draw (portable RNG) or the greedy argmax, with
// the action's log-probability under log_softmax(logits).
#pragma once

#include <cstdint>

#include "common/util/rng.hpp"

namespace srmt::model {

struct SampledAction {
  int32_t action = 0;
  float log_prob = 0.0f;
};

// One draw from softmax(logits) (inverse CDF on a 53-bit uniform from `rng`).
SampledAction SampleAction(const float* logits,  // (N)
                           int num_actions, util::Rng& rng);
// argmax (lowest index on ties).
SampledAction GreedyAction(const float* logits,  // (N)
                           int num_actions);

}  // namespace srmt::model

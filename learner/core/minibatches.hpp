// Split of one training iteration's experience into SGD minibatches (Sample Factory's).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace srmt::learner {

// SF Learner._get_minibatches: experience_size / batch_size minibatches of sample indices
// into the (K*T) experience buffer. Without shuffling: contiguous slices in order. With
// shuffling: the experience is cut into blocks of `recurrence` consecutive samples (so a
// block never leaves its trajectory when T % recurrence == 0), the blocks are permuted with
// rng (SF uses numpy's global RNG; ours is explicit for determinism), and the permuted
// sequence is split evenly. experience_size must be a multiple of batch_size and of
// recurrence.
std::vector<std::vector<int64_t>> make_minibatches(int64_t experience_size, int64_t batch_size,
                                                   int64_t recurrence, bool shuffle,
                                                   std::mt19937_64& rng);

}  // namespace srmt::learner

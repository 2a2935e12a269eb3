// A trajectory chunk as the actor cuts it (TrajectoryChunk) and as the trajectory
// topic carries it (transport::TrajectoryMessage): moved across, arrays never copied.
#pragma once

#include <cstdint>
#include <string>

#include "common/rollout/trajectory.hpp"
#include "common/transport/messages.hpp"

namespace srmt::rollout {

// The message of `chunk` for `experiment`; `sequence_number` is the (worker, env) sequence
// the trajectory reader checks (the chunk's own `sequence` counts per worker).
transport::TrajectoryMessage ToMessage(TrajectoryChunk&& chunk, const std::string& experiment,
                                       int64_t sequence_number);

// Environments per worker that the learner's chunk order tells apart.
inline constexpr int64_t kMaxEnvsPerWorker = 65536;

// The chunk of a message whose header was checked (three-dimensional obs_shape {C, m, m},
// shared_memory_size == num_agents, env_id below kMaxEnvsPerWorker:
// learner/dds/chunk_validation.hpp). Its `sequence` is sequence_number * kMaxEnvsPerWorker +
// env_id: chunk r of env e, like the rollout worker's own per-worker count r * E + e, orders
// as (r, e), so the learner trains on a batch in the same order as in one process (its order
// is (version, sequence, worker)) and a fleet run repeats an in-process one.
TrajectoryChunk FromMessage(transport::TrajectoryMessage&& message);

}  // namespace srmt::rollout

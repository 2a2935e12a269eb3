// What every process of a run derives from its experiment config, in one place: the SRMT
// model's config, the trajectory chunk's shape, and each rollout worker's seed. srmt_train,
// srmt_learner, srmt_actor and srmt_bc all resolve a config through these.
#pragma once

#include <cstdint>

#include "common/config/config.hpp"
#include "common/model/config.hpp"
#include "common/rollout/trajectory.hpp"

namespace srmt::config {

// The model the config describes (model.* after its preset, the window from env.obs_radius);
// throws util::CheckError naming a bad key.
model::ModelConfig ModelConfigFrom(const Config& config);

// The chunks of this run: sampling.rollout steps of env.num_agents agents of `model`.
rollout::ChunkShape ChunkShapeFrom(const Config& config, const model::ModelConfig& model);

// Rollout worker `worker_id`'s seed in its `session`-th session (an actor process starts a new
// session after losing its learner; srmt_train's workers have one, session 0).
uint64_t WorkerSeed(const Config& config, int worker_id, int64_t session = 0);

}  // namespace srmt::config

// The actor half of an in-process training run (srmt_train): the config's rollout workers in
// threads of their own behind rollout::LocalActors, which the learner's in-process trainer
// drives without linking the actor.
#pragma once

#include <memory>

#include "common/config/config.hpp"
#include "common/rollout/local_actors.hpp"

namespace srmt::actor {

// sampling.num_workers workers of sampling.num_envs_per_worker environments (the config's
// episodes), worker i with id i and seed config::WorkerSeed(config, i), on `sink` and
// `weights` (which must outlive them). Checkpoint state: "ACTS", the count, each worker's state.
std::unique_ptr<rollout::LocalActors> MakeLocalActors(const config::Config& config,
                                                      rollout::ChunkSink* sink,
                                                      rollout::WeightsSource* weights);

// MakeLocalActors with `config` bound (a copy): what RunLocalTraining takes.
rollout::LocalActorsFactory LocalActorsFor(const config::Config& config);

}  // namespace srmt::actor

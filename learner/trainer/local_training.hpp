// An in-process training run: the learner loop (learner_loop.hpp) in the calling thread and N
// rollout workers in threads of their own (rollout::LocalActors, which the program makes with
// actor::LocalActorsFor: this library does not link the actor), joined by the in-process seam;
// live progress, a run folder (resolved config, metrics JSONL, final weights) and the split of
// time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/model/config.hpp"
#include "common/rollout/local_actors.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {

// The run's settings (LearnerRunSettings: budgets in agent-steps as Sample Factory's
// env_steps, run folder, progress, checkpoints, resume, initial weights) and the workers'.
// Checkpoints of synchronous runs (sampling.async_rl false) hold the workers' states, so that
// a resumed run continues exactly as if never stopped; a resumed run continues in its run
// folder (or run_dir when set), with fresh workers when the checkpoint has no actor states. The
// config must describe the checkpoint's model.
struct LocalTrainingOptions : LearnerRunSettings {
  // The rollout workers are the config's sampling.num_workers (srmt_train --actors sets it).
  // Set from outside (a signal handler) to end the run early; the workers and the learner loop
  // share it (a failing worker sets it too). nullptr: a flag of the run's own.
  std::atomic<bool>* stop = nullptr;
  // Makes the rollout workers on the run's queue and weights (actor::LocalActorsFor(config)).
  rollout::LocalActorsFactory make_actors;
};

// The learner loop's result (weights, counters, curve; `received_samples` are the agent-steps
// budgets count) and the workers' side: their collection counts and time split summed.
struct LocalTrainingResult : LearnerLoopResult {
  rollout::RolloutTimings workers;
  int num_actors = 0;
  // Collected agent-steps per second of the run.
  double agent_steps_per_second() const {
    return seconds > 0 ? double(workers.agent_steps) / seconds : 0.0;
  }
};

// Throws std::invalid_argument / config::ConfigError on a bad configuration.
LocalTrainingResult RunLocalTraining(const LocalTrainingOptions& options);

// "throughput: ... agent-steps/s; time: env x%, inference y%, ..." for the end of a run.
void PrintThroughputSplit(std::ostream& os, const LocalTrainingResult& result);

}  // namespace srmt::learner

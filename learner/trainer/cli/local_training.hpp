// An in-process training run: the learner loop (learner_loop.hpp) in the calling thread and N
// rollout workers in threads of their own, joined by the in-process seam; live progress, a run
// folder (resolved config, metrics JSONL, final weights) and the split of time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/srmt/config.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {

// The run's settings (LearnerRunSettings: budgets in agent-steps as Sample Factory's
// env_steps, run folder, progress, checkpoints, resume, initial weights) and the workers'.
// Checkpoints of synchronous runs (sampling.async_rl false) hold the workers' states, so that
// a resumed run continues exactly as if never stopped; a resumed run continues in its run
// folder (or run_dir when set), with fresh workers when the checkpoint has no actor states. The
// config must describe the checkpoint's model.
struct LocalTrainingOptions : LearnerRunSettings {
  int num_actors = 0;  // <= 0: sampling.num_workers
  // Set from outside (a signal handler) to end the run early; the workers and the learner loop
  // share it (a failing worker sets it too). nullptr: a flag of the run's own.
  std::atomic<bool>* stop = nullptr;
};

struct LocalTrainingResult {
  model::ModelConfig model;
  std::vector<float> params;  // final weights, in the model's layout order
  int64_t version = 0;
  int64_t agent_steps = 0;  // collected by the workers
  int64_t env_steps = 0;    // environment steps (agent_steps / agents)
  int64_t trained_samples = 0;
  int64_t dropped_chunks = 0;
  int64_t episodes = 0;
  double seconds = 0.0;
  // Time split: worker seconds summed over workers; learning is the learner thread's.
  double env_seconds = 0.0, inference_seconds = 0.0, assembly_seconds = 0.0;
  double waiting_seconds = 0.0, pushing_seconds = 0.0, learning_seconds = 0.0;
  int num_actors = 0;
  std::vector<CurvePoint> curve;
  int64_t received_samples = 0;         // agent-steps the learner received (budgets count these)
  std::string last_checkpoint;          // the newest checkpoint folder written; empty: none
  bool budget_already_reached = false;  // a resumed run at its budget: nothing done or rewritten
  double agent_steps_per_second() const { return seconds > 0 ? agent_steps / seconds : 0.0; }
};

// Throws std::invalid_argument / config::ConfigError on a bad configuration.
LocalTrainingResult RunLocalTraining(const LocalTrainingOptions& options);

// "throughput: ... agent-steps/s; time: env x%, inference y%, ..." for the end of a run.
void PrintThroughputSplit(std::ostream& os, const LocalTrainingResult& result);

}  // namespace srmt::learner

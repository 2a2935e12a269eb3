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

struct LocalTrainingOptions {
  config::Config config;
  // Budgets; <= 0 takes the config's experiment.train_for_env_steps / train_for_seconds.
  // Env steps count every agent's step (Sample Factory's env_steps for multi-agent envs).
  int64_t max_env_steps = 0;
  double max_seconds = 0.0;
  int num_actors = 0;  // <= 0: sampling.num_workers
  // Stop once the mean CSR of the last `csr_window` training episodes reaches this (> 1: never).
  double stop_at_csr = 2.0;
  int csr_window = 200;
  std::string run_dir;               // empty: no files written
  std::ostream* progress = nullptr;  // live progress lines; nullptr: silent
  double progress_every_s = 5.0;
  // Set from outside (a signal handler) to end the run early; the workers and the learner loop
  // share it (a failing worker sets it too). nullptr: a flag of the run's own.
  std::atomic<bool>* stop = nullptr;
  // Checkpoints (LearnerLoopOptions): in synchronous runs (sampling.async_rl false) they hold
  // the workers' states, so that a resumed run continues exactly as if never stopped.
  bool checkpoints = true;
  double checkpoint_every_s = -1.0;  // < 0: experiment.save_every_sec
  // Continue this checkpoint's run (FindResumePoint) in its run folder (or run_dir when set):
  // the learner, the workers (when the checkpoint has their states; else fresh workers), the
  // counters and metrics. The config must describe the same model.
  std::shared_ptr<const ResumePoint> resume;
  std::string init_weights;  // LearnerLoopOptions::init_weights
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

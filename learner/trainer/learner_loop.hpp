// The learner's main loop, shared by srmt_train (in-process actors) and srmt_learner (actors
// over DDS): take chunks from a ChunkSource, train when a batch is held, publish every new
// weights version, keep the episode-metrics window, write progress lines, metrics.jsonl,
// checkpoints and the final weights into the run folder. Where chunks come from and where
// weights go are the two interfaces below; the loop itself knows no transport.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.hpp"
#include "common/rollout/seam.hpp"
#include "common/model/config.hpp"

namespace srmt::learner {

class DataParallel;
class PpoLearner;
struct ResumePoint;

// What every learner run is given, whoever runs the loop: srmt_train's in-process run
// (LocalTrainingOptions) and srmt_learner over DDS (LearnerProcessOptions) extend it, and hand
// it to the loop as it is.
struct LearnerRunSettings {
  config::Config config;
  // Budgets; <= 0 takes experiment.train_for_env_steps / train_for_seconds. Agent-steps are
  // counted as the learner receives them (every agent's step of every chunk, dropped ones
  // included), as Sample Factory counts env_steps.
  int64_t max_env_steps = 0;
  double max_seconds = 0.0;
  // Stop once the mean CSR of the last `csr_window` training episodes reaches this (> 1: never).
  double stop_at_csr = 2.0;
  int csr_window = 200;
  std::string run_dir;  // empty: no files written
  // The command's flags a resumed run keeps (e.g. {"--max-env-steps": "1200000"}), written to
  // <run_dir>/options.json at the start of every run, new or resumed; null: no file.
  nlohmann::json command_flags;
  std::ostream* progress = nullptr;  // live progress lines; nullptr: silent
  double progress_every_s = 5.0;
  // A fresh run starts from these weights (safetensors of the same model, e.g. srmt_bc's
  // behaviour cloning) instead of the reference initialisation; ignored on resume.
  std::string init_weights;
  // Checkpoints (training_checkpoint.hpp) into <run_dir>/checkpoints, always between an update
  // and the publication of its weights: every this many seconds (< 0: experiment.
  // save_every_sec; 0: after every update), at the end of the run and when stopped early
  // (then of the last update). experiment.keep_checkpoints are kept. Needs run_dir.
  bool checkpoints = true;
  double checkpoint_every_s = -1.0;
  // Continue the run of this checkpoint (FindResumePoint): the learner's state, counters,
  // learning curve, episode window and elapsed time (budgets count from the original start);
  // metrics.jsonl keeps its lines up to the checkpoint's version and is appended to. The
  // caller restores its actors' states itself. nullptr: a new run.
  std::shared_ptr<const ResumePoint> resume;
  // Data-parallel training over several processes (learner/trainer/data_parallel.hpp): this
  // process is rank parallel->rank(); rank 0 runs RunLearnerLoop, the others
  // RunLearnerFollower with the same config. nullptr (or one rank): this process alone.
  DataParallel* parallel = nullptr;
  // This rank's share of the minibatch rows, in workers (<= 0: nn::NumThreads()). N ranks
  // train bit for bit as one process with the sum of their workers as threads.
  int rank_workers = 0;
};

struct LearnerLoopOptions : LearnerRunSettings {
  // Set from outside (a signal handler, a test) to end the run early; the loop then finishes
  // like at a budget (final weights and summary written).
  const std::atomic<bool>* stop = nullptr;
  // Called after every update, before the new weights are published (a hook for in-process
  // runs and tests); may be empty.
  std::function<void(const PpoLearner&)> after_update;
  // In-process runs: the workers' state, taken after every update before its weights are
  // published (the workers then wait for them, so the state is exact); the checkpoint of the
  // run's end, written later, carries the state of its last update. Empty: checkpoints
  // without actor states (actors over DDS, asynchronous sampling).
  std::function<std::string()> save_actors;
  // Called after every update with the numbers of its metrics.jsonl line (name, value: loss,
  // kl, lr, csr, ...), e.g. for the learner's metrics topic; may be empty.
  std::function<void(const std::vector<std::pair<std::string, double>>&)> on_update_metrics;
  // false: summary.json is left to the caller (LoopSummary of the result plus its own fields,
  // written once the loop has returned), unless the run's last checkpoint failed.
  bool write_summary = true;
};

// Ranks > 0 of a data-parallel run: the same learner as rank 0's RunLearnerLoop, trained on the
// experience rank 0 hands out, until rank 0's loop ends. Writes nothing. Returns the updates.
int64_t RunLearnerFollower(const LearnerRunSettings& settings);

// One point of the learning curve (after an update).
struct CurvePoint {
  int64_t agent_steps = 0;
  double seconds = 0.0;
  double csr = 0.0;  // mean over the last csr_window training episodes
  double isr = 0.0;
  int64_t episodes = 0;
};

struct LearnerLoopResult {
  model::ModelConfig model;
  std::vector<float> params;  // final weights, in the model's layout order
  int64_t version = 0;
  int64_t received_samples = 0;  // agent-steps in the chunks received
  int64_t received_chunks = 0;
  int64_t trained_samples = 0;
  int64_t dropped_chunks = 0;  // for policy lag
  // Updates refused whole, and minibatch steps skipped, for inputs, a loss or gradients that
  // were not finite (PpoLearner::Train); the weights kept their last good values.
  int64_t refused_updates = 0;
  int64_t skipped_minibatches = 0;
  int64_t episodes = 0;
  double seconds = 0.0;
  double learning_seconds = 0.0;  // in PpoLearner::Train
  std::vector<CurvePoint> curve;
  std::string last_checkpoint;  // the newest checkpoint folder written; empty: none
  int checkpoints_written = 0;
  // A resumed run already at its budget: nothing was trained and nothing in the run folder
  // was rewritten (summary.json, final.safetensors, metrics.jsonl stay as they were).
  bool budget_already_reached = false;
};

// summary.json's fields for a run's result.
nlohmann::json LoopSummary(const LearnerLoopResult& result);

// Runs until a budget, the CSR goal or `stop`; throws std::invalid_argument /
// config::ConfigError on a bad configuration. `reports` may be nullptr (no episode metrics).
LearnerLoopResult RunLearnerLoop(const LearnerLoopOptions& options, rollout::ChunkSource& chunks,
                                 rollout::WeightsPublisher& weights,
                                 rollout::EpisodeReports* reports);

}  // namespace srmt::learner

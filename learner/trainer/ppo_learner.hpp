// The PPO learner: gathers trajectory chunks into one training iteration's experience, drops
// chunks past max_policy_lag, computes GAE with the bootstrap value, runs the epochs and
// minibatches through SrmtModel::TrainStep with the chunked PPO loss, global-norm clipping
// and Adam, steps the adaptive-KL learning rate, and versions the weights after each update.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/model/model.hpp"
#include "common/nn/params.hpp"
#include "common/rollout/trajectory.hpp"
#include "learner/core/gae.hpp"
#include "learner/core/lr_scheduler.hpp"
#include "learner/core/ppo_loss.hpp"
#include "learner/core/running_mean_std.hpp"

namespace srmt::learner {

class DataParallel;

struct PpoLearnerConfig {
  int64_t batch_size = 16384;  // samples (agent-steps) per minibatch
  int64_t num_batches_per_epoch = 16;
  int64_t num_epochs = 1;
  int64_t recurrence = 1;
  bool shuffle_minibatches = false;
  // Rows per forward/backward chunk of the SGD step (0: the model's memory bound).
  int64_t chunk_rows = 0;
  int64_t max_policy_lag = 1;
  double max_grad_norm = 4.0;  // 0: no clipping
  nn::AdamConfig adam;         // lr is taken from the scheduler
  PpoLossConfig loss;
  AdvantagesConfig advantages;
  LrSchedulerConfig lr;
  bool normalize_returns = false;
  bool dropout = true;  // GPT-2 dropout in training (ModelConfig::dropout)
  uint64_t seed = 42;
  int64_t experience_size() const { return batch_size * num_batches_per_epoch; }
};

// The learner settings of an experiment config.
PpoLearnerConfig PpoLearnerConfigFrom(const config::Config& config);

// What one update did.
struct TrainStats {
  int64_t version = 0;     // the weights version after the update
  PpoLossStats loss;       // of the last minibatch
  double kl_mean = 0.0;    // over all minibatches of the update
  double grad_norm = 0.0;  // last minibatch, before clipping
  double lr = 0.0;         // after the update
  int64_t samples = 0;     // experience size
  int64_t valid_samples = 0;
  double value_mean = 0.0;       // behaviour values of the valid samples
  double advantage_mean = 0.0;   // unnormalised
  double seconds = 0.0;          // the update's wall time (preparing + SGD)
  double prepare_seconds = 0.0;  // layout, bootstrap values, GAE
  // Not finite, so not applied: the whole update when its advantages, returns or bootstrap
  // values are not finite, or when every minibatch was skipped (weights, Adam, the version and
  // the returns normaliser stay as they were); skipped: the minibatches whose loss or gradient
  // norm was not finite (their step is not applied).
  bool refused = false;
  int64_t skipped_minibatches = 0;
  std::string refusal;  // what was not finite, for the log
  // Stopped between two minibatches (set_stop's flag): nothing applied, as if the update had
  // never begun (weights, Adam, scheduler, returns normaliser and generator as they were);
  // its samples are dropped.
  bool interrupted = false;
};

// Everything an update depends on besides the chunks, for checkpoints: ImportState of an
// ExportState continues bitwise as if the learner had never stopped.
struct PpoLearnerState {
  std::vector<float> params;  // the model's, in its layout order
  std::vector<float> adam_m, adam_v;
  int64_t adam_step = 0;
  nlohmann::json scheduler;  // LrScheduler::ToJson
  RunningMeanStdState returns_normalizer;
  std::string rng;  // the dropout / minibatch-shuffle generator (std::mt19937_64 text form)
  int64_t version = 0;
  int64_t dropped_chunks = 0, dropped_samples = 0;
  // Chunks still held at export (they are not saved).
  int64_t held_chunks = 0, held_samples = 0;
};

class PpoLearner {
 public:
  // Initialises the model's weights from config.seed (the reference initialisation).
  PpoLearner(const model::ModelConfig& model, const PpoLearnerConfig& config);

  // Offers a chunk for the next update. A chunk whose weights are max_policy_lag or more
  // versions old is dropped (counted) and false returned, as is one holding a value outside its
  // range (refused_chunks); a chunk of the wrong shape throws.
  bool Add(rollout::TrajectoryChunk chunk);
  // Whether enough samples for one update are held.
  bool Ready() const;
  // One update on experience_size samples (the oldest chunks held); the version increases.
  TrainStats Train();
  // A flag (a stop signal's) that interrupts an update between two minibatches, so that a
  // stop never waits out a whole update (seconds on a large model). Not under data
  // parallelism: every rank must finish the update it began.
  void set_stop(const std::atomic<bool>* stop) { stop_ = stop; }

  int64_t version() const { return version_; }
  int64_t dropped_chunks() const { return dropped_chunks_; }
  // Chunks Add refused for a value outside its range (learner/core/value_ranges.hpp), and why
  // the last one was.
  int64_t refused_chunks() const { return refused_chunks_; }
  const std::string& last_refusal() const { return last_refusal_; }
  int64_t dropped_samples() const { return dropped_samples_; }
  int64_t held_samples() const;
  const model::SrmtModel<float>& model() const { return model_; }
  model::SrmtModel<float>& model() { return model_; }
  const LrScheduler& scheduler() const { return scheduler_; }
  const PpoLearnerConfig& config() const { return config_; }

  // Data parallel over `parallel`'s ranks (learner/trainer/data_parallel.hpp): collective,
  // every rank calls it right after construction; this rank computes `workers` of every
  // minibatch's worker shares (> 0; the ranks' workers together split the rows as one process
  // with that many threads would). Rank 0 then trains as before, handing each update's
  // experience to the other ranks, which run Follow(); nullptr or one rank: no-op.
  void SetDataParallel(DataParallel* parallel, int workers);
  // Rank 0: this learner's state (weights, Adam, schedule, generator, version) to every rank;
  // call it before the first update and after ImportState. Ranks > 0: see Follow.
  void ShareState();
  // Rank 0: ends the other ranks' Follow (call it once, when training ends).
  void ReleaseFollowers();
  // Ranks > 0: take rank 0's states and experience and train on them exactly as rank 0 does,
  // until rank 0 calls ReleaseFollowers. Returns the number of updates done.
  int64_t Follow();
  int total_workers() const { return total_workers_; }

  PpoLearnerState ExportState() const;
  // Replaces the whole state (the held chunks are discarded); throws std::invalid_argument
  // when the state does not fit this learner's model or scheduler, leaving it unchanged.
  void ImportState(const PpoLearnerState& state);

 private:
  // The oldest experience_size() samples of the held chunks, in a fixed order (Train).
  std::vector<rollout::TrajectoryChunk> TakeExperience();
  void DropStale();
  // The update on `taken` (Train's body; every rank's in data-parallel training).
  TrainStats TrainOn(std::vector<rollout::TrajectoryChunk> taken,
                     std::chrono::steady_clock::time_point t_begin);
  // What an update's steps change (weights, Adam, scheduler, generator), kept to undo the
  // update whole: an exploding step, or a stop in its middle.
  struct UpdateUndo {
    std::vector<float> params, adam_m, adam_v;
    int64_t adam_step = 0;
    LrScheduler scheduler;
    std::mt19937_64 rng;
  };
  UpdateUndo KeepForUndo();
  void Undo(const UpdateUndo& undo);
  bool parallel() const;
  void Send(std::vector<uint8_t> message);

  PpoLearnerConfig config_;
  model::SrmtModel<float> model_;
  nn::Adam<float> adam_;
  LrScheduler scheduler_;
  RunningMeanStd returns_normalizer_;
  std::mt19937_64 rng_;
  const std::atomic<bool>* stop_ = nullptr;
  int64_t version_ = 0;
  int64_t dropped_chunks_ = 0, dropped_samples_ = 0;
  int64_t refused_chunks_ = 0;
  std::string last_refusal_;
  std::vector<rollout::TrajectoryChunk> held_;
  DataParallel* parallel_ = nullptr;
  int first_worker_ = 0, local_workers_ = 0, total_workers_ = 0;  // data parallel: this rank's
};

}  // namespace srmt::learner

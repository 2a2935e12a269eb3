// Rollout workers in the learner's own process (srmt_train): the learner side drives them
// through this contract, the actor layer makes them (actor::MakeLocalActors), and the program
// that needs both passes the one to the other, so that neither library links the other.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/rollout/episode_metrics.hpp"
#include "common/rollout/seam.hpp"

namespace srmt::rollout {

// Where a worker's time went (seconds) and how much it did.
struct RolloutTimings {
  double env = 0.0;        // EnvPool::Step (incl. episode starts)
  double inference = 0.0;  // SrmtModel::Infer
  double assembly = 0.0;   // batch, sampling, chunk filling, memory update
  double waiting = 0.0;    // for weights (synchronous mode)
  double pushing = 0.0;    // in ChunkSink::Push (back-pressure)
  int64_t env_steps = 0;   // environment steps (one per env per step)
  int64_t agent_steps = 0;
  int64_t chunks = 0;

  RolloutTimings& operator+=(const RolloutTimings& o) {
    env += o.env;
    inference += o.inference;
    assembly += o.assembly;
    waiting += o.waiting;
    pushing += o.pushing;
    env_steps += o.env_steps;
    agent_steps += o.agent_steps;
    chunks += o.chunks;
    return *this;
  }
};

// The config's sampling.num_workers rollout workers, each in a thread of its own once started,
// pushing chunks into one sink and taking weights from one source; their finished episodes are
// the learner's EpisodeReports.
class LocalActors : public EpisodeReports {
 public:
  // Starts every worker's thread; a worker that throws sets `stop` (ending the others and the
  // learner loop) and its error is kept for Join.
  virtual void Start(std::atomic<bool>& stop) = 0;
  // Joins the threads (the caller has set the stop flag and closed the sink), then rethrows the
  // first worker's error, if any.
  virtual void Join() = 0;
  virtual int size() const = 0;
  // Every worker's state, for checkpoints (call while they are between rollouts), and back;
  // LoadState throws checkpoint::CheckpointError, naming `what`, on a state of another run.
  virtual std::string SaveState() const = 0;
  virtual void LoadState(const std::string& state, const std::string& what) = 0;
  // The workers' time split and counts, summed.
  virtual RolloutTimings timings() const = 0;
};

// Makes a run's local actors on the seam's two ends they use (the run's config bound in by
// the program: actor::LocalActorsFor).
using LocalActorsFactory =
    std::function<std::unique_ptr<LocalActors>(ChunkSink* sink, WeightsSource* weights)>;

}  // namespace srmt::rollout

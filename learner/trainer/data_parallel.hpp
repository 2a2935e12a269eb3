// Data-parallel training of one PpoLearner over several processes (ranks). Every rank holds
// the same model, Adam moments, learning-rate schedule and generator. Rank 0 is the learner
// everyone else sees: it takes the chunks (from its actors), writes the run folder and
// checkpoints and publishes the weights; it hands each update's experience to every rank. Each
// rank computes its workers' share of every minibatch's gradients (model::WorkerSlice), the
// shares are summed in worker order, and every rank applies the same step: the one a single
// process with all the ranks' workers would apply, bit for bit (PpoLearner checks after every
// update that the ranks' weights agree).
//
// This interface is the transport of the collectives (learner/mpi implements it over MPI,
// InProcessGroup below over threads); the protocol on top of it is PpoLearner's
// (SetDataParallel, ShareState, Follow, ReleaseFollowers).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.hpp"
#include "common/rollout/trajectory.hpp"

namespace srmt::learner {

struct PpoLearnerState;

class DataParallel {
 public:
  virtual ~DataParallel() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Rank 0's `bytes` into every rank's `bytes` (resized there).
  virtual void Broadcast(std::vector<uint8_t>& bytes) = 0;
  // Every rank's `bytes`, in rank order, on every rank.
  virtual std::vector<std::vector<uint8_t>> AllGather(const std::vector<uint8_t>& bytes) = 0;
  // model::WorkerSlice::ordered_sum over the ranks in rank order: rank r > 0 receives rank
  // r-1's running sums into `sums`, add_own(r > 0) adds its own, it passes them to rank r+1,
  // and the last rank's sums (the totals) end in every rank's `sums`.
  using Buffers = std::vector<std::pair<float*, int64_t>>;
  virtual void OrderedSum(const Buffers& sums, const std::function<void(bool)>& add_own) = 0;
};

// `ranks` DataParallel endpoints joined in this process, for ranks run as threads (tests).
std::vector<std::unique_ptr<DataParallel>> InProcessGroup(int ranks);

// What every rank takes from rank 0 at the start (rank 0's values after a resume's stored
// flags): the resolved config, sent as YAML (the other ranks need none of rank 0's files), the
// kernels' threads (<= 0: as built) and each rank's workers (LearnerRunSettings::rank_workers).
struct SharedRun {
  config::Config config;
  int threads = 0;
  int rank_workers = 0;
};
// Collective, the first call of a data-parallel run; `run` is read on rank 0 only.
SharedRun ShareRun(DataParallel& parallel, const SharedRun& run);

// The protocol's messages, rank 0 to every rank.
// kChunks: chunks of the next update's experience (an update's come in messages of a bounded
// size, so that no rank holds the experience twice); kTrain: train on the chunks received.
enum class ParallelCommand : uint8_t { kState = 1, kChunks = 2, kTrain = 3, kStop = 4 };

std::vector<uint8_t> EncodeState(const PpoLearnerState& state);
std::vector<uint8_t> EncodeChunks(const std::vector<rollout::TrajectoryChunk>& chunks);
// The message's command (the first byte); throws std::invalid_argument when it has none.
ParallelCommand CommandOf(const std::vector<uint8_t>& message);
// Decoders of a whole message (its command byte first); throw std::invalid_argument on a
// message that is cut short, too long or of another command.
PpoLearnerState DecodeState(const std::vector<uint8_t>& message);
std::vector<rollout::TrajectoryChunk> DecodeChunks(const std::vector<uint8_t>& message);

// A 64-bit digest of a float buffer's bits (FNV-1a over 8-byte words), to compare ranks.
uint64_t BitsDigest(const std::vector<float>& values);

}  // namespace srmt::learner

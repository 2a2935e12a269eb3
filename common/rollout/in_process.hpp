// The in-process seam: a bounded chunk queue (back-pressure) and an atomically swapped weights
// snapshot, for an actor-learner run inside one process.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "common/rollout/seam.hpp"

namespace srmt::rollout {

// A bounded FIFO of chunks: the actors' sink and the learner's source. Push blocks while
// `capacity` chunks are queued.
class ChunkQueue : public ChunkSink, public ChunkSource {
 public:
  explicit ChunkQueue(size_t capacity);

  bool Push(TrajectoryChunk chunk) override;
  // The oldest chunk; waits up to `timeout`; nullopt on time-out or when closed and empty.
  std::optional<TrajectoryChunk> Pop(std::chrono::milliseconds timeout) override;
  // Wakes every waiter; later Pushes return false, Pops drain what is left.
  void Close();

  size_t size() const;
  size_t capacity() const { return capacity_; }
  // Time producers spent blocked in Push (back-pressure), summed over producers.
  double blocked_seconds() const;

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable not_full_, not_empty_;
  std::deque<TrajectoryChunk> chunks_;
  bool closed_ = false;
  double blocked_seconds_ = 0.0;
};

// Holds the newest snapshot as a shared_ptr swapped under a lock; readers keep the snapshot
// they took alive for as long as they need it.
// The learner's publisher and the actors' source.
class InProcessWeights : public WeightsSource, public WeightsPublisher {
 public:
  // Versions must increase.
  void Publish(std::shared_ptr<const WeightsSnapshot> snapshot);
  // A snapshot of a copy of `params`.
  void Publish(int64_t version, const std::vector<float>& params) override;
  std::shared_ptr<const WeightsSnapshot> Newest() const override;
  std::shared_ptr<const WeightsSnapshot> WaitNewer(int64_t version,
                                                   const std::atomic<bool>& stop) override;
  // Wakes WaitNewer callers so they can see a stop flag.
  void NotifyAll();

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::shared_ptr<const WeightsSnapshot> newest_;
};

// A sink that keeps every chunk pushed, in order (tests, tools): never full, never closed.
class CollectingSink : public ChunkSink {
 public:
  bool Push(TrajectoryChunk chunk) override {
    chunks.push_back(std::move(chunk));
    return true;
  }
  std::vector<TrajectoryChunk> chunks;
};

}  // namespace srmt::rollout

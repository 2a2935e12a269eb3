// The actor-learner seam, both halves. Actors push trajectory chunks into a ChunkSink and take
// versioned weights from a WeightsSource; the learner takes chunks from a ChunkSource, publishes
// weights through a WeightsPublisher and hears of finished episodes from EpisodeReports. The
// in-process implementation lives beside it (in_process.hpp); actor/dds and learner/dds
// implement the same over the DDS topics.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "common/rollout/episode_metrics.hpp"
#include "common/rollout/trajectory.hpp"

namespace srmt::rollout {

// Where actors deliver chunks. Push may block (back-pressure, never loss); it returns false
// when the sink is closed and the chunk was not taken.
class ChunkSink {
 public:
  virtual ~ChunkSink() = default;
  virtual bool Push(TrajectoryChunk chunk) = 0;
};

// One published set of parameters, immutable once published.
struct WeightsSnapshot {
  int64_t version = 0;
  std::vector<float> params;  // in the model's ParamLayout order
};

// Where actors get weights. Newest never blocks; actors switch weights between steps only.
class WeightsSource {
 public:
  virtual ~WeightsSource() = default;
  // The newest snapshot, or nullptr before the first one.
  virtual std::shared_ptr<const WeightsSnapshot> Newest() const = 0;
  // Blocks until a snapshot newer than `version` exists or `stop` is set; returns the newest
  // (possibly still `version`'s when stopped).
  virtual std::shared_ptr<const WeightsSnapshot> WaitNewer(int64_t version,
                                                           const std::atomic<bool>& stop) = 0;
};

// Where the learner gets trajectory chunks (the in-process queue, the DDS trajectory topic).
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // The next chunk, waiting at most `timeout`; nullopt when none came.
  virtual std::optional<TrajectoryChunk> Pop(std::chrono::milliseconds timeout) = 0;
};

// Where new weights go: once before training (version 0, or the resumed version) and after
// every update. Versions increase.
class WeightsPublisher {
 public:
  virtual ~WeightsPublisher() = default;
  virtual void Publish(int64_t version, const std::vector<float>& params) = 0;
};

// What the actors report besides chunks: the episodes they finished.
class EpisodeReports {
 public:
  virtual ~EpisodeReports() = default;
  // The metrics of the episodes finished since the last call.
  virtual std::vector<EpisodeMetrics> DrainEpisodes() = 0;
};

}  // namespace srmt::rollout

// The actor-learner seam: a sink for trajectory chunks and a source of versioned weights.
// The in-process implementation lives beside it; the DDS transport implements the same two.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "actor/rollout/trajectory.hpp"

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

}  // namespace srmt::rollout

// The actor side of the seam over DDS: a ChunkSink that publishes on the trajectory topic and a
// WeightsSource that follows the weights topic (common/rollout/seam.hpp).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "common/rollout/seam.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "common/transport/weights_channel.hpp"

namespace srmt::actor {

// The trajectory writer profile for chunks of at most kSmallChunkBytes: the same QoS as
// kTrajectoryWriterProfile with 64 chunks in flight instead of 8 (deploy/profiles/*.xml).
inline constexpr const char* kTrajectoryWriterSmallProfile = "srmt_trajectory_writer_small";
inline constexpr int64_t kSmallChunkBytes = int64_t(1) << 20;

struct DdsChunkSinkOptions {
  std::string experiment;
  std::string profile = transport::kTrajectoryWriterProfile;
  // How long one chunk may wait for a reader and for room (then it is dropped and counted).
  std::chrono::milliseconds push_bound{30000};
};

// Converts chunks to messages (moved, not copied) and pushes them; numbers them per
// (worker, env), the sequence the learner's reader checks for gaps. The numbering outlives the
// workers that push through it, so a worker re-created for a new learner continues it.
class DdsChunkSink : public rollout::ChunkSink {
 public:
  // `stop` (may be nullptr) ends a blocked Push within ~100 ms; it must outlive the sink.
  DdsChunkSink(transport::Participant& participant, DdsChunkSinkOptions options,
               const std::atomic<bool>* stop);

  // False only when `stop` is set (the chunk was not taken). A chunk given up on after
  // push_bound is counted in stats().dropped and reported, and Push returns true: the worker
  // goes on, as it would after a loss it cannot repair.
  bool Push(rollout::TrajectoryChunk chunk) override;
  transport::TrajectoryWriterStats stats() const { return writer_.stats(); }
  int matched_readers() const { return writer_.matched_readers(); }
  bool zero_copy() const { return writer_.zero_copy(); }  // the profiles chose zero-copy blocks

 private:
  DdsChunkSinkOptions options_;
  const std::atomic<bool>* stop_;
  transport::TrajectoryWriter writer_;
  std::mutex mu_;
  std::map<std::pair<int32_t, int32_t>, int64_t> next_sequence_;
};

struct DdsWeightsSourceOptions {
  std::string experiment;
  // Parameters a snapshot must have (the model's ParamLayout size); others are refused.
  int64_t num_params = 0;
  // Synchronous sampling waits for a newer version; when none came within
  // max(patience, 3 x the usual wait for one), WaitNewer returns the current one
  // and, until a newer one comes, returns at once: the actor keeps collecting on it. So a
  // learner short of data (an actor died or is stopped) still gets its batch. Zero: wait
  // without a bound.
  std::chrono::milliseconds patience{5000};
  // The actor's model config (ModelConfig::ToJson); weights of another model (another core or
  // head count with the same parameter count) are refused. Empty: not checked.
  std::string model_config;
  // After patience ran out on version v, WaitNewer does not wait through the next
  // `free_run_versions` versions either (the fleet is short of an actor: waiting out the
  // patience on every version would cost it per update), then waits again as usual.
  int64_t free_run_versions = 8;
  // While the first weights have not come although a writer is matched, the reader is made
  // anew after this long (so its match starts over and the writer sends its newest again):
  // Fast DDS 2.9.1 now and then never delivers a TRANSIENT_LOCAL sample to a late-joining
  // reader (eProsima/Fast-DDS#3822; seen here about once in ten restarts of a learner). Zero:
  // never.
  std::chrono::milliseconds first_weights_rematch{5000};
  // The learner process ("host:pid", from its status) whose weights to take; empty: any
  // (transport::WeightsReaderOptions::publisher).
  std::string learner = {};
  // Each version's arrival (transport::WeightsReaderOptions::on_newest), for every reader of
  // this source.
  transport::WeightsArrival on_newest = {};
  // The topic to read (transport::kRelayWeightsTopic: from this host's relay).
  std::string topic = transport::kWeightsTopic;
};

// The newest weights of the weights topic as WeightsSnapshots (copied out of the message
// once per version). Thread-safe.
class DdsWeightsSource : public rollout::WeightsSource {
 public:
  DdsWeightsSource(transport::Participant& participant, DdsWeightsSourceOptions options);

  std::shared_ptr<const rollout::WeightsSnapshot> Newest() const override;
  std::shared_ptr<const rollout::WeightsSnapshot> WaitNewer(int64_t version,
                                                            const std::atomic<bool>& stop) override;

  int matched_writers() const { return Reader()->matched_writers(); }
  // Times the reader was made anew while waiting for the first weights.
  int64_t rematches() const { return rematches_.load(); }
  // Versions refused: wrong parameter count, another model config, or weights not finite.
  int64_t refused() const { return refused_.load(); }
  // Why the last one was refused ("" before any).
  std::string last_refusal() const {
    std::lock_guard lock(mu_);
    return last_refusal_;
  }
  int64_t patience_expired() const { return patience_expired_.load(); }

 private:
  // The snapshot of the reader's newest message (cached per version); nullptr before one.
  std::shared_ptr<const rollout::WeightsSnapshot> Convert(
      const std::shared_ptr<const transport::WeightsMessage>& message) const;

  std::shared_ptr<transport::WeightsReader> Reader() const;
  // The options every reader of this source is made with (first and after a re-match).
  transport::WeightsReaderOptions ReaderOptions() const;

  DdsWeightsSourceOptions options_;
  transport::Participant& participant_;
  mutable std::mutex reader_mu_;  // guards the pointer; the reader itself is thread-safe
  std::shared_ptr<transport::WeightsReader> reader_;
  std::atomic<int64_t> rematches_{0};
  mutable std::mutex mu_;
  mutable std::shared_ptr<const rollout::WeightsSnapshot> cached_;
  mutable int64_t refused_version_ = -1;
  mutable std::atomic<int64_t> refused_{0};
  mutable std::string last_refusal_;               // guarded by mu_
  int64_t patience_spent_on_ = -1;                 // the version WaitNewer stopped waiting beyond
  int64_t free_run_below_ = -1;                    // no waiting on versions below this
  std::chrono::duration<double> usual_wait_{0.0};  // moving average of successful waits
  std::atomic<int64_t> patience_expired_{0};
};

}  // namespace srmt::actor

// The trajectory topic: actors push chunks, the learner takes them; RELIABLE, KEEP_ALL with
// resource limits, so a slow learner blocks actors (bounded, retried) instead of losing data.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "common/transport/messages.hpp"
#include "common/transport/participant.hpp"

namespace srmt::transport {

struct TrajectoryWriterOptions {
  std::string topic = kTrajectoryTopic;
  std::string profile = kTrajectoryWriterProfile;
  // How long one Push may block in all (waiting for a reader, then for room in the histories:
  // each write blocks up to the profile's max_blocking_time and is retried) before the chunk
  // is dropped, counted and reported.
  std::chrono::milliseconds push_bound{30000};
};

struct TrajectoryWriterStats {
  int64_t sent = 0;             // chunks the writer accepted
  int64_t dropped = 0;          // chunks given up on after push_bound (each reported)
  int64_t dropped_at_stop = 0;  // of those, the ones still waiting for room when the run
                                // stopped (never sent, so not lost on the way)
  int64_t retries = 0;          // writes that timed out on a full history and were retried;
                                // on the zero-copy path, pushes that waited for credits
  int64_t no_reader_waits = 0;  // pushes that had to wait for a reader to match
};

class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(Participant& participant, TrajectoryWriterOptions options = {});
  ~TrajectoryWriter();

  // Sends `chunk` (type_version and publish_time_ns filled in here); blocks while no reader
  // is matched or the histories are full, up to push_bound, or until `*stop` is set (seen
  // within ~100 ms). False: dropped (counted in stats().dropped and reported as
  // EventKind::kChunkDropped, with the reason). One Push at a time; others wait.
  bool Push(TrajectoryMessage chunk, const std::atomic<bool>* stop = nullptr);
  TrajectoryWriterStats stats() const;
  int matched_readers() const;
  // Whether this writer took the zero-copy path (the profiles file defines profile +
  // kZeroCopySuffix); the reader must have taken it too.
  bool zero_copy() const;
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const;
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct TrajectoryReaderOptions {
  std::string topic = kTrajectoryTopic;
  std::string profile = kTrajectoryReaderProfile;
  std::string experiment;  // when not empty, chunks of other experiments are refused
};

struct TrajectoryReaderStats {
  int64_t taken = 0;    // chunks handed out
  int64_t refused = 0;  // chunks that failed a check (reported as kSampleInvalid)
  int64_t missing = 0;  // sequence numbers skipped per (worker, env) (reported as kSequenceGap)
  // DDS's data-available notifications (of chunks, or of zero-copy blocks): what arrives,
  // whether or not anyone takes it (a learner busy updating still sees this grow; a deaf
  // reader does not).
  int64_t deliveries = 0;

  TrajectoryReaderStats& operator+=(const TrajectoryReaderStats& o) {
    taken += o.taken;
    refused += o.refused;
    missing += o.missing;
    deliveries += o.deliveries;
    return *this;
  }
};

class TrajectoryReader {
 public:
  explicit TrajectoryReader(Participant& participant, TrajectoryReaderOptions options = {});
  ~TrajectoryReader();

  // The next chunk, waiting at most `timeout`; nullopt when none came.
  std::optional<TrajectoryMessage> Take(std::chrono::milliseconds timeout);
  TrajectoryReaderStats stats() const;
  int matched_writers() const;
  bool zero_copy() const;
  // Fault injection (tests): deletes the DDS reader, so that nothing arrives any more while
  // the participant's other readers and the writers go on: a reader gone deaf. Call it from
  // the thread that takes.
  void Deafen();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srmt::transport

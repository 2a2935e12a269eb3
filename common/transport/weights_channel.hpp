// The weights topic: the learner publishes versioned, checksummed parameters; every actor,
// late joiners included, gets the newest at once (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/transport/messages.hpp"
#include "common/transport/participant.hpp"

namespace srmt::transport {

struct WeightsWriterOptions {
  std::string topic = kWeightsTopic;
  std::string profile = kWeightsWriterProfile;
  // Publish keeps the message's publish_time_ns instead of stamping its own: a relay passes
  // on the learner's time (CDR path).
  bool keep_publish_time = false;
};

class WeightsWriter {
 public:
  explicit WeightsWriter(Participant& participant, WeightsWriterOptions options = {});
  ~WeightsWriter();

  // Publishes experiment, version, model_config and params of `weights` (its type_version,
  // checksum and, unless keep_publish_time, publish_time_ns are ignored and filled in here);
  // returns the CRC-32C sent.
  // Throws std::runtime_error when the write fails, or on the zero-copy path when the weights
  // do not fit its blocks (more parts than the profile's history keeps, an experiment name
  // of 128 bytes or more, a model config over 16 KiB).
  uint32_t Publish(const WeightsMessage& weights);
  // True when the loaded profiles chose the zero-copy blocks (topics.hpp, kZeroCopySuffix).
  bool zero_copy() const;
  int matched_readers() const;
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const;
  // True once every matched reader acknowledged everything published.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A version's arrival at a reader: its number, the writer's publish time and the arrival time
// (system_clock, ns).
using WeightsArrival =
    std::function<void(int64_t version, int64_t publish_time_ns, int64_t arrival_time_ns)>;

struct WeightsReaderOptions {
  std::string topic = kWeightsTopic;
  std::string profile = kWeightsReaderProfile;
  std::string experiment;  // when not empty, samples of other experiments are refused
  // When not empty ("host:pid"): on the zero-copy path, only weights that process wrote are
  // taken; others are ignored. A killed learner's blocks stay readable in shared memory until
  // its participant's lease ends, so a reader made for a restarted learner would otherwise
  // get the dead one's newest version. (On the CDR path a dead writer sends nothing.)
  std::string publisher;
  // Called on the listener thread for each version that becomes the newest, with the
  // writer's publish time and this reader's arrival time (system_clock, ns): how long a version
  // takes to reach the actors (tests/multihost/netns_scale.sh). Must not block.
  WeightsArrival on_newest;
};

// Keeps the newest valid weights. Samples with another type version, another experiment or a
// wrong checksum are refused and reported (EventKind::kSampleInvalid); older versions than
// the newest are ignored.
class WeightsReader {
 public:
  explicit WeightsReader(Participant& participant, WeightsReaderOptions options = {});
  ~WeightsReader();

  // The newest weights, or nullptr before the first; never blocks.
  std::shared_ptr<const WeightsMessage> Newest() const;
  // Waits at most `timeout` for weights newer than `version`; returns the newest then
  // (nullptr or version's own when none came).
  std::shared_ptr<const WeightsMessage> WaitNewer(int64_t version,
                                                  std::chrono::milliseconds timeout) const;
  int matched_writers() const;
  bool zero_copy() const;    // as WeightsWriter::zero_copy
  int64_t accepted() const;  // samples handed out as newest
  int64_t refused() const;   // samples that failed a check

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srmt::transport

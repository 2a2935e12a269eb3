// The metrics topic: name/value pairs from every process (losses, throughput, episode stats)
// for the monitor and the learner's logs.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "common/transport/messages.hpp"
#include "common/transport/participant.hpp"

namespace srmt::transport {

struct MetricsChannelOptions {
  std::string topic = kMetricsTopic;
  std::string writer_profile = kMetricsWriterProfile;
  std::string reader_profile = kMetricsReaderProfile;
};

class MetricsWriter {
 public:
  explicit MetricsWriter(Participant& participant, MetricsChannelOptions options = {});
  ~MetricsWriter();
  // Publishes `metrics` (type_version and wall_time_s filled in); throws when the write fails.
  void Publish(const MetricsMessage& metrics);
  int matched_readers() const;
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class MetricsReader {
 public:
  explicit MetricsReader(Participant& participant, MetricsChannelOptions options = {});
  ~MetricsReader();
  // The next metrics sample, waiting at most `timeout`.
  std::optional<MetricsMessage> Take(std::chrono::milliseconds timeout);
  int matched_writers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srmt::transport

// The status topic: every process's heartbeat; its writers hold a liveliness lease, so a
// reader learns when a process stops (crashed or hung) within the lease.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/transport/messages.hpp"
#include "common/transport/participant.hpp"

namespace srmt::transport {

struct StatusChannelOptions {
  std::string topic = kStatusTopic;
  std::string writer_profile = kStatusWriterProfile;
  std::string reader_profile = kStatusReaderProfile;
};

class StatusWriter {
 public:
  explicit StatusWriter(Participant& participant, StatusChannelOptions options = {});
  ~StatusWriter();
  // Publishes `status` (type_version and wall_time_s filled in); throws when the write fails.
  void Publish(const StatusMessage& status);
  int matched_readers() const;
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One status writer (one process) as a reader knows it: who, and whether its lease holds.
struct StatusWriterLiveliness {
  ProcessIdentity from;
  bool alive = false;
  double changed_wall_s = 0.0;  // when `alive` last changed (seconds since the Unix epoch)
};

class StatusReader {
 public:
  explicit StatusReader(Participant& participant, StatusChannelOptions options = {});
  ~StatusReader();
  // The next heartbeat, waiting at most `timeout`.
  std::optional<StatusMessage> Take(std::chrono::milliseconds timeout);
  // Status writers alive by their lease (changes are reported as kLivelinessChanged).
  int alive_writers() const;
  int matched_writers() const;
  // Every status writer this reader has had a heartbeat from, alive or not by its lease (a
  // killed process turns not alive within the lease; one that exits cleanly too).
  std::vector<StatusWriterLiveliness> writers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads heartbeats for `window` and returns the first from another process (host or pid not
// this one's) that `match` accepts: a process looks for a rival (a second learner of its
// experiment, an actor with its worker id) before it joins.
std::optional<StatusMessage> FindRival(StatusReader& reader, const ProcessIdentity& self,
                                       const std::function<bool(const StatusMessage&)>& match,
                                       std::chrono::milliseconds window);

}  // namespace srmt::transport

// Trajectory writer (bounded blocking with retry, drops counted) and reader (sequence checks).
#include "common/transport/trajectory_channel.hpp"

#include <fmt/format.h>

#include <atomic>
#include <mutex>

#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"

namespace srmt::transport {

struct TrajectoryWriter::Impl {
  TrajectoryWriterOptions options;
  DdsWriter<msg::TrajectoryPubSubType> writer;
  msg::Trajectory sample;
  std::mutex push_mutex;  // one Push at a time
  mutable std::mutex stats_mutex;
  TrajectoryWriterStats stats;

  void Count(int64_t TrajectoryWriterStats::*field) {
    std::lock_guard lock(stats_mutex);
    ++(stats.*field);
  }

  Impl(Participant& p, TrajectoryWriterOptions o)
      : options(std::move(o)), writer(p.impl(), options.topic, options.profile) {}

  bool Drop(const TrajectoryMessage& chunk, const std::string& why) {
    Count(&TrajectoryWriterStats::dropped);
    writer.events().Report(EventKind::kChunkDropped, options.topic,
                           fmt::format("dropped chunk worker {} env {} sequence {}: {}",
                                       chunk.worker_id, chunk.env_id, chunk.sequence_number, why));
    return false;
  }
};

TrajectoryWriter::TrajectoryWriter(Participant& participant, TrajectoryWriterOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

TrajectoryWriter::~TrajectoryWriter() = default;

bool TrajectoryWriter::Push(TrajectoryMessage chunk, const std::atomic<bool>* stop) {
  std::lock_guard lock(impl_->push_mutex);
  const auto deadline = std::chrono::steady_clock::now() + impl_->options.push_bound;
  const auto stopped = [stop] { return stop != nullptr && stop->load(); };
  constexpr std::chrono::milliseconds kSlice{100};
  if (impl_->writer.matched().Get() == 0) {
    impl_->Count(&TrajectoryWriterStats::no_reader_waits);
    while (!impl_->writer.matched().WaitAtLeast(1, kSlice)) {
      if (stopped()) return impl_->Drop(chunk, "stopped while waiting for a reader");
      if (std::chrono::steady_clock::now() >= deadline) {
        return impl_->Drop(chunk, fmt::format("no reader matched within {} ms",
                                              impl_->options.push_bound.count()));
      }
    }
  }
  chunk.type_version = msg::TRAJECTORY_TYPE_VERSION;
  chunk.publish_time_ns = NowNs();
  // Identity fields stay in `chunk` for the drop report; arrays move into the sample.
  MoveToIdl(chunk, impl_->sample);
  while (true) {
    const auto rc = impl_->writer.Write(impl_->sample);
    if (rc == ReturnCode_t::RETCODE_OK) {
      impl_->Count(&TrajectoryWriterStats::sent);
      return true;
    }
    const bool full =
        rc == ReturnCode_t::RETCODE_TIMEOUT || rc == ReturnCode_t::RETCODE_OUT_OF_RESOURCES;
    if (!full) return impl_->Drop(chunk, fmt::format("write failed (code {})", rc()));
    impl_->Count(&TrajectoryWriterStats::retries);
    if (stopped()) return impl_->Drop(chunk, "stopped while the histories were full");
    if (std::chrono::steady_clock::now() >= deadline) {
      return impl_->Drop(
          chunk, fmt::format("histories stayed full for {} ms", impl_->options.push_bound.count()));
    }
  }
}

TrajectoryWriterStats TrajectoryWriter::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

int TrajectoryWriter::matched_readers() const { return impl_->writer.matched().Get(); }

bool TrajectoryWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->writer.matched().WaitAtLeast(n, timeout);
}

bool TrajectoryWriter::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  return impl_->writer.WaitForAcknowledgments(timeout);
}

struct TrajectoryReader::Impl {
  TrajectoryReaderOptions options;
  // Before the reader: its data callback counts here until the reader is deleted.
  std::atomic<int64_t> deliveries{0};
  DdsReader<msg::TrajectoryPubSubType> reader;
  std::mutex take_mutex;  // one Take at a time; guards next_sequence
  mutable std::mutex stats_mutex;
  TrajectoryReaderStats stats;
  std::map<std::pair<int32_t, int32_t>, int64_t> next_sequence;  // per (worker, env)

  Impl(Participant& p, TrajectoryReaderOptions o)
      : options(std::move(o)),
        reader(p.impl(), options.topic, options.profile,
               [this](eprosima::fastdds::dds::DataReader*) { deliveries.fetch_add(1); }) {}

  std::string Check(const msg::Trajectory& s) const {
    if (s.type_version() != msg::TRAJECTORY_TYPE_VERSION) {
      return fmt::format("chunk worker {} env {} sequence {}: type version {}, expected {}",
                         s.worker_id(), s.env_id(), s.sequence_number(), s.type_version(),
                         msg::TRAJECTORY_TYPE_VERSION);
    }
    if (!options.experiment.empty() && s.experiment() != options.experiment) {
      return fmt::format("chunk of experiment '{}', expected '{}'", s.experiment(),
                         options.experiment);
    }
    return {};
  }

  // Counts and reports skipped sequence numbers; a lower one means the actor restarted.
  void TrackSequence(int32_t worker, int32_t env, int64_t sequence) {
    auto [it, inserted] = next_sequence.try_emplace({worker, env}, sequence);
    if (!inserted && sequence > it->second) {
      const int64_t missing = sequence - it->second;
      {
        std::lock_guard lock(stats_mutex);
        stats.missing += missing;
      }
      reader.events().Report(EventKind::kSequenceGap, options.topic,
                             fmt::format("worker {} env {}: {} chunk(s) missing before sequence {}",
                                         worker, env, missing, sequence),
                             missing);
    }
    it->second = sequence + 1;
  }
};

TrajectoryReader::TrajectoryReader(Participant& participant, TrajectoryReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

TrajectoryReader::~TrajectoryReader() = default;

std::optional<TrajectoryMessage> TrajectoryReader::Take(std::chrono::milliseconds timeout) {
  std::lock_guard lock(impl_->take_mutex);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    msg::Trajectory s;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (!impl_->reader.Take(s, std::max<std::chrono::nanoseconds>(left, {}))) return std::nullopt;
    if (std::string problem = impl_->Check(s); !problem.empty()) {
      {
        std::lock_guard stats_lock(impl_->stats_mutex);
        ++impl_->stats.refused;
      }
      impl_->reader.events().Report(EventKind::kSampleInvalid, impl_->options.topic, problem);
      continue;
    }
    TrajectoryMessage chunk = MoveFromIdl(s);
    impl_->TrackSequence(chunk.worker_id, chunk.env_id, chunk.sequence_number);
    std::lock_guard stats_lock(impl_->stats_mutex);
    ++impl_->stats.taken;
    return chunk;
  }
}

TrajectoryReaderStats TrajectoryReader::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  TrajectoryReaderStats s = impl_->stats;
  s.deliveries = impl_->deliveries.load();
  return s;
}

void TrajectoryReader::Deafen() {
  std::lock_guard lock(impl_->take_mutex);
  impl_->reader.Detach();
}

int TrajectoryReader::matched_writers() const { return impl_->reader.listener().matched().Get(); }

}  // namespace srmt::transport

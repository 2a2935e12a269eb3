// Trajectory writer (bounded blocking with retry, drops counted) and reader (sequence checks),
// over the CDR type or, where the profiles file has the zero-copy profiles, over blocks
// (trajectory_blocks.hpp).
#include "common/transport/trajectory_channel.hpp"

#include <fmt/format.h>

#include <atomic>
#include <mutex>

#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"
#include "common/transport/topics.hpp"
#include "common/transport/trajectory_blocks.hpp"

namespace srmt::transport {

struct TrajectoryWriter::Impl {
  TrajectoryWriterOptions options;
  TransportEvents& events;
  std::unique_ptr<DdsWriter<msg::TrajectoryPubSubType>> writer;  // CDR path
  std::unique_ptr<ChunkBlockWriter> blocks;                      // zero-copy path
  msg::Trajectory sample;
  std::mutex push_mutex;  // one Push at a time
  mutable std::mutex stats_mutex;
  TrajectoryWriterStats stats;

  Impl(Participant& p, TrajectoryWriterOptions o) : options(std::move(o)), events(p.events()) {
    const std::string block_profile = options.profile + kZeroCopySuffix;
    if (p.impl()->HasWriterProfile(block_profile)) {
      blocks = std::make_unique<ChunkBlockWriter>(p.impl(), options.topic, block_profile);
    } else {
      writer = std::make_unique<DdsWriter<msg::TrajectoryPubSubType>>(p.impl(), options.topic,
                                                                      options.profile);
    }
  }

  const MatchedCount& matched() const { return blocks ? blocks->matched() : writer->matched(); }

  void Count(int64_t TrajectoryWriterStats::*field, int64_t n = 1) {
    std::lock_guard lock(stats_mutex);
    stats.*field += n;
  }

  bool Drop(const TrajectoryMessage& chunk, const std::string& why) {
    Count(&TrajectoryWriterStats::dropped);
    events.Report(EventKind::kChunkDropped, options.topic,
                  fmt::format("dropped chunk worker {} env {} sequence {}: {}", chunk.worker_id,
                              chunk.env_id, chunk.sequence_number, why));
    return false;
  }

  bool PushCdr(TrajectoryMessage& chunk, std::chrono::steady_clock::time_point deadline,
               const std::function<bool()>& stopped) {
    // Identity fields stay in `chunk` for the drop report; arrays move into the sample.
    MoveToIdl(chunk, sample);
    while (true) {
      const auto rc = writer->Write(sample);
      if (rc == ReturnCode_t::RETCODE_OK) {
        Count(&TrajectoryWriterStats::sent);
        return true;
      }
      const bool full =
          rc == ReturnCode_t::RETCODE_TIMEOUT || rc == ReturnCode_t::RETCODE_OUT_OF_RESOURCES;
      if (!full) return Drop(chunk, fmt::format("write failed (code {})", rc()));
      Count(&TrajectoryWriterStats::retries);
      if (stopped()) return Drop(chunk, "stopped while the histories were full");
      if (std::chrono::steady_clock::now() >= deadline) {
        return Drop(chunk,
                    fmt::format("histories stayed full for {} ms", options.push_bound.count()));
      }
    }
  }

  bool PushBlocks(const TrajectoryMessage& chunk, std::chrono::steady_clock::time_point deadline,
                  const std::function<bool()>& stopped) {
    int64_t waits = 0;
    const std::string problem = blocks->Write(chunk, deadline, stopped, &waits);
    Count(&TrajectoryWriterStats::retries, waits);
    if (!problem.empty()) return Drop(chunk, problem);
    Count(&TrajectoryWriterStats::sent);
    return true;
  }
};

TrajectoryWriter::TrajectoryWriter(Participant& participant, TrajectoryWriterOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

TrajectoryWriter::~TrajectoryWriter() = default;

bool TrajectoryWriter::Push(TrajectoryMessage chunk, const std::atomic<bool>* stop) {
  std::lock_guard lock(impl_->push_mutex);
  const auto deadline = std::chrono::steady_clock::now() + impl_->options.push_bound;
  const std::function<bool()> stopped = [stop] { return stop != nullptr && stop->load(); };
  constexpr std::chrono::milliseconds kSlice{100};
  if (impl_->matched().Get() == 0) {
    impl_->Count(&TrajectoryWriterStats::no_reader_waits);
    while (!impl_->matched().WaitAtLeast(1, kSlice)) {
      if (stopped()) {
        impl_->Count(&TrajectoryWriterStats::dropped_at_stop);
        return impl_->Drop(chunk, "stopped while waiting for a reader");
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        return impl_->Drop(chunk, fmt::format("no reader matched within {} ms",
                                              impl_->options.push_bound.count()));
      }
    }
  }
  chunk.type_version = msg::TRAJECTORY_TYPE_VERSION;
  chunk.publish_time_ns = NowNs();
  const bool sent = impl_->blocks ? impl_->PushBlocks(chunk, deadline, stopped)
                                  : impl_->PushCdr(chunk, deadline, stopped);
  if (!sent && stopped()) impl_->Count(&TrajectoryWriterStats::dropped_at_stop);
  return sent;
}

TrajectoryWriterStats TrajectoryWriter::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

int TrajectoryWriter::matched_readers() const { return impl_->matched().Get(); }

bool TrajectoryWriter::zero_copy() const { return impl_->blocks != nullptr; }

bool TrajectoryWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->matched().WaitAtLeast(n, timeout);
}

bool TrajectoryWriter::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  return impl_->blocks ? impl_->blocks->WaitForAcknowledgments(timeout)
                       : impl_->writer->WaitForAcknowledgments(timeout);
}

struct TrajectoryReader::Impl {
  TrajectoryReaderOptions options;
  TransportEvents& events;
  // Before the readers: their data callbacks count here until the readers are deleted.
  std::atomic<int64_t> deliveries{0};
  std::mutex take_mutex;  // one Take at a time; guards next_sequence
  mutable std::mutex stats_mutex;
  TrajectoryReaderStats stats;
  std::map<std::pair<int32_t, int32_t>, int64_t> next_sequence;  // per (worker, env)
  // Last: destroyed first, so no callback outlives the state above.
  std::unique_ptr<DdsReader<msg::TrajectoryPubSubType>> reader;  // CDR path
  std::unique_ptr<ChunkBlockReader> blocks;                      // zero-copy path

  Impl(Participant& p, TrajectoryReaderOptions o) : options(std::move(o)), events(p.events()) {
    const std::string block_profile = options.profile + kZeroCopySuffix;
    if (p.impl()->HasReaderProfile(block_profile)) {
      blocks = std::make_unique<ChunkBlockReader>(
          p.impl(), options.topic, block_profile, options.experiment,
          [this] { deliveries.fetch_add(1); }, [this](const std::string& why) { Refuse(why); });
    } else {
      reader = std::make_unique<DdsReader<msg::TrajectoryPubSubType>>(
          p.impl(), options.topic, options.profile,
          [this](eprosima::fastdds::dds::DataReader*) { deliveries.fetch_add(1); });
    }
  }

  void Refuse(const std::string& problem) {
    {
      std::lock_guard stats_lock(stats_mutex);
      ++stats.refused;
    }
    events.Report(EventKind::kSampleInvalid, options.topic, problem);
  }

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

  std::optional<TrajectoryMessage> TakeCdr(std::chrono::steady_clock::time_point deadline) {
    while (true) {
      msg::Trajectory s;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (!reader->Take(s, std::max<std::chrono::nanoseconds>(left, {}))) return std::nullopt;
      if (std::string problem = Check(s); !problem.empty()) {
        Refuse(problem);
        continue;
      }
      return MoveFromIdl(s);
    }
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
      events.Report(EventKind::kSequenceGap, options.topic,
                    fmt::format("worker {} env {}: {} chunk(s) missing before sequence {}", worker,
                                env, missing, sequence),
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
  std::optional<TrajectoryMessage> chunk =
      impl_->blocks ? impl_->blocks->Take(timeout) : impl_->TakeCdr(deadline);
  if (!chunk) return std::nullopt;
  impl_->TrackSequence(chunk->worker_id, chunk->env_id, chunk->sequence_number);
  std::lock_guard stats_lock(impl_->stats_mutex);
  ++impl_->stats.taken;
  return chunk;
}

TrajectoryReaderStats TrajectoryReader::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  TrajectoryReaderStats s = impl_->stats;
  s.deliveries = impl_->deliveries.load();
  return s;
}

void TrajectoryReader::Deafen() {
  std::lock_guard lock(impl_->take_mutex);
  if (impl_->blocks) {
    impl_->blocks->Detach();
  } else {
    impl_->reader->Detach();
  }
}

bool TrajectoryReader::zero_copy() const { return impl_->blocks != nullptr; }

int TrajectoryReader::matched_writers() const {
  return impl_->blocks ? impl_->blocks->matched().Get() : impl_->reader->listener().matched().Get();
}

}  // namespace srmt::transport

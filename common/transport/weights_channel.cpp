// Weights writer and reader over srmt::msg::Weights.
#include "common/transport/weights_channel.hpp"

#include <fmt/format.h>

#include <condition_variable>
#include <mutex>
#include <stdexcept>

#include "common/checkpoint/crc32c.hpp"
#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"
#include "srmt_idl/weightsPubSubTypes.h"

namespace srmt::transport {

namespace {

uint32_t ParamsChecksum(const std::vector<float>& params) {
  return checkpoint::Crc32c(params.data(), params.size() * sizeof(float));
}

}  // namespace

struct WeightsWriter::Impl {
  DdsWriter<msg::WeightsPubSubType> writer;
  std::mutex mutex;     // one Publish at a time
  msg::Weights sample;  // reused: its params buffer keeps its capacity between publishes

  Impl(Participant& p, const WeightsWriterOptions& o) : writer(p.impl(), o.topic, o.profile) {}
};

WeightsWriter::WeightsWriter(Participant& participant, WeightsWriterOptions options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

WeightsWriter::~WeightsWriter() = default;

uint32_t WeightsWriter::Publish(const WeightsMessage& weights) {
  std::lock_guard lock(impl_->mutex);
  msg::Weights& s = impl_->sample;
  s.type_version(msg::WEIGHTS_TYPE_VERSION);
  s.experiment(weights.experiment);
  s.version(weights.version);
  s.model_config(weights.model_config);
  s.params().assign(weights.params.begin(), weights.params.end());
  s.checksum(ParamsChecksum(s.params()));
  s.publish_time_ns(NowNs());
  const auto rc = impl_->writer.Write(s);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(
        fmt::format("dds: writing weights version {} failed (code {})", weights.version, rc()));
  }
  return s.checksum();
}

int WeightsWriter::matched_readers() const { return impl_->writer.matched().Get(); }

bool WeightsWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->writer.matched().WaitAtLeast(n, timeout);
}

bool WeightsWriter::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  return impl_->writer.WaitForAcknowledgments(timeout);
}

struct WeightsReader::Impl {
  WeightsReaderOptions options;
  TransportEvents& events;
  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  std::shared_ptr<WeightsMessage> newest;  // handed out as const
  // The params buffer of a retired snapshot nobody held any more: the next sample is
  // deserialised into it, so a steady stream of versions allocates (and page-faults) nothing.
  std::vector<float> spare;
  int64_t accepted = 0;
  int64_t refused = 0;
  // Last: destroyed first, so no listener callback outlives the state above.
  std::unique_ptr<DdsReader<msg::WeightsPubSubType>> reader;

  Impl(Participant& p, WeightsReaderOptions o) : options(std::move(o)), events(p.events()) {
    reader = std::make_unique<DdsReader<msg::WeightsPubSubType>>(
        p.impl(), options.topic, options.profile,
        [this](eprosima::fastdds::dds::DataReader* r) { OnData(r); });
  }

  // Listener thread: takes every available sample, keeps the newest that passes the checks.
  void OnData(eprosima::fastdds::dds::DataReader* r) {
    while (true) {
      msg::Weights s;
      {
        std::lock_guard lock(mutex);
        s.params(std::move(spare));
        spare = {};
      }
      if (!DdsReader<msg::WeightsPubSubType>::TakeNowFrom(r, s)) {
        Recycle(std::move(s.params()));
        return;
      }
      std::string problem = Check(s);
      if (!problem.empty()) {
        Recycle(std::move(s.params()));
        {
          std::lock_guard lock(mutex);
          ++refused;
        }
        events.Report(EventKind::kSampleInvalid, options.topic, problem);
        continue;
      }
      auto w = std::make_shared<WeightsMessage>();
      w->type_version = s.type_version();
      w->experiment = std::move(s.experiment());
      w->version = s.version();
      w->publish_time_ns = s.publish_time_ns();
      w->checksum = s.checksum();
      w->model_config = std::move(s.model_config());
      w->params = std::move(s.params());
      {
        std::lock_guard lock(mutex);
        if (newest != nullptr && w->version <= newest->version) {
          if (spare.capacity() == 0) spare = std::move(w->params);
          continue;
        }
        std::shared_ptr<WeightsMessage> old = std::move(newest);
        newest = std::move(w);
        ++accepted;
        // Only this reader hands out references, under this mutex: a count of 1 means no
        // caller still holds the old snapshot.
        if (old != nullptr && old.use_count() == 1 && spare.capacity() == 0) {
          spare = std::move(old->params);
        }
      }
      changed.notify_all();
    }
  }

  void Recycle(std::vector<float> buffer) {
    std::lock_guard lock(mutex);
    if (spare.capacity() == 0) spare = std::move(buffer);
  }

  std::string Check(const msg::Weights& s) const {
    if (s.type_version() != msg::WEIGHTS_TYPE_VERSION) {
      return fmt::format("weights version {}: type version {}, expected {}", s.version(),
                         s.type_version(), msg::WEIGHTS_TYPE_VERSION);
    }
    if (!options.experiment.empty() && s.experiment() != options.experiment) {
      return fmt::format("weights version {} of experiment '{}', expected '{}'", s.version(),
                         s.experiment(), options.experiment);
    }
    const uint32_t crc = ParamsChecksum(s.params());
    if (crc != s.checksum()) {
      return fmt::format("weights version {}: CRC-32C {:08x}, header says {:08x}", s.version(), crc,
                         s.checksum());
    }
    return {};
  }
};

WeightsReader::WeightsReader(Participant& participant, WeightsReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {
  impl_->OnData(impl_->reader->raw());  // samples that arrived before the callback could take them
}

WeightsReader::~WeightsReader() = default;

std::shared_ptr<const WeightsMessage> WeightsReader::Newest() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->newest;
}

std::shared_ptr<const WeightsMessage> WeightsReader::WaitNewer(
    int64_t version, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  impl_->changed.wait_for(
      lock, timeout, [&] { return impl_->newest != nullptr && impl_->newest->version > version; });
  return impl_->newest;
}

int WeightsReader::matched_writers() const { return impl_->reader->listener().matched().Get(); }

int64_t WeightsReader::accepted() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->accepted;
}

int64_t WeightsReader::refused() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->refused;
}

}  // namespace srmt::transport

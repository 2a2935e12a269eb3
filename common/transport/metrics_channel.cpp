// Metrics writer and reader over srmt::msg::Metrics.
#include "common/transport/metrics_channel.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"

namespace srmt::transport {

struct MetricsWriter::Impl {
  DdsWriter<msg::MetricsPubSubType> writer;
  Impl(Participant& p, const MetricsChannelOptions& o)
      : writer(p.impl(), o.topic, o.writer_profile) {}
};

MetricsWriter::MetricsWriter(Participant& participant, MetricsChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

MetricsWriter::~MetricsWriter() = default;

void MetricsWriter::Publish(const MetricsMessage& metrics) {
  msg::Metrics s = ToIdl(metrics);
  s.type_version(msg::METRICS_TYPE_VERSION);
  s.wall_time_s(static_cast<double>(NowNs()) * 1e-9);
  const auto rc = impl_->writer.Write(s);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: writing metrics failed (code {})", rc()));
  }
}

int MetricsWriter::matched_readers() const { return impl_->writer.matched().Get(); }

bool MetricsWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->writer.matched().WaitAtLeast(n, timeout);
}

struct MetricsReader::Impl {
  MetricsChannelOptions options;
  DdsReader<msg::MetricsPubSubType> reader;
  Impl(Participant& p, MetricsChannelOptions o)
      : options(std::move(o)), reader(p.impl(), options.topic, options.reader_profile) {}
};

MetricsReader::MetricsReader(Participant& participant, MetricsChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

MetricsReader::~MetricsReader() = default;

std::optional<MetricsMessage> MetricsReader::Take(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    msg::Metrics s;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (!impl_->reader.Take(s, std::max<std::chrono::nanoseconds>(left, {}))) return std::nullopt;
    if (s.type_version() != msg::METRICS_TYPE_VERSION) {
      impl_->reader.events().Report(
          EventKind::kSampleInvalid, impl_->options.topic,
          fmt::format("metrics from {} pid {}: type version {}, expected {}", s.host(), s.pid(),
                      s.type_version(), msg::METRICS_TYPE_VERSION));
      continue;
    }
    return FromIdl(s);
  }
}

int MetricsReader::matched_writers() const { return impl_->reader.listener().matched().Get(); }

}  // namespace srmt::transport

// Status writer and reader over srmt::msg::Status.
#include "common/transport/status_channel.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"

namespace srmt::transport {

struct StatusWriter::Impl {
  DdsWriter<msg::StatusPubSubType> writer;
  Impl(Participant& p, const StatusChannelOptions& o)
      : writer(p.impl(), o.topic, o.writer_profile) {}
};

StatusWriter::StatusWriter(Participant& participant, StatusChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

StatusWriter::~StatusWriter() = default;

void StatusWriter::Publish(const StatusMessage& status) {
  msg::Status s = ToIdl(status);
  s.type_version(msg::STATUS_TYPE_VERSION);
  s.wall_time_s(static_cast<double>(NowNs()) * 1e-9);
  const auto rc = impl_->writer.Write(s);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: writing status failed (code {})", rc()));
  }
}

int StatusWriter::matched_readers() const { return impl_->writer.matched().Get(); }

bool StatusWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->writer.matched().WaitAtLeast(n, timeout);
}

struct StatusReader::Impl {
  StatusChannelOptions options;
  DdsReader<msg::StatusPubSubType> reader;
  Impl(Participant& p, StatusChannelOptions o)
      : options(std::move(o)), reader(p.impl(), options.topic, options.reader_profile) {}
};

StatusReader::StatusReader(Participant& participant, StatusChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

StatusReader::~StatusReader() = default;

std::optional<StatusMessage> StatusReader::Take(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    msg::Status s;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (!impl_->reader.Take(s, std::max<std::chrono::nanoseconds>(left, {}))) return std::nullopt;
    if (s.type_version() != msg::STATUS_TYPE_VERSION) {
      impl_->reader.events().Report(
          EventKind::kSampleInvalid, impl_->options.topic,
          fmt::format("status from {} pid {}: type version {}, expected {}", s.host(), s.pid(),
                      s.type_version(), msg::STATUS_TYPE_VERSION));
      continue;
    }
    return FromIdl(s);
  }
}

int StatusReader::alive_writers() const { return impl_->reader.listener().alive_writers(); }

int StatusReader::matched_writers() const { return impl_->reader.listener().matched().Get(); }

}  // namespace srmt::transport

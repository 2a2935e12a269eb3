// Status writer and reader over srmt::msg::Status.
#include "common/transport/status_channel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <map>
#include <mutex>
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

namespace {
double WallNow() { return static_cast<double>(NowNs()) * 1e-9; }
}  // namespace

struct StatusReader::Impl {
  using Guid = EndpointGuid;
  StatusChannelOptions options;
  DdsReader<msg::StatusPubSubType> reader;
  mutable std::mutex mutex;
  std::map<Guid, StatusWriterLiveliness> writers;  // by the writer's GUID

  Impl(Participant& p, StatusChannelOptions o)
      : options(std::move(o)), reader(p.impl(), options.topic, options.reader_profile) {
    reader.mutable_listener().set_on_writer_liveliness([this](const Guid& guid, bool alive) {
      std::lock_guard lock(mutex);
      auto it = writers.find(guid);
      if (it == writers.end() || it->second.alive == alive) return;
      it->second.alive = alive;
      it->second.changed_wall_s = WallNow();
    });
  }
  ~Impl() { reader.mutable_listener().set_on_writer_liveliness(nullptr); }

  void Heard(const eprosima::fastdds::dds::SampleInfo& info, const ProcessIdentity& from) {
    const Guid guid = GuidOf(info.publication_handle);
    std::lock_guard lock(mutex);
    // A new writer is alive (it just wrote); later changes come from its lease only, so a
    // heartbeat still queued from before a crash does not bring a dead process back.
    auto [it, added] = writers.try_emplace(guid);
    it->second.from = from;
    if (added) {
      it->second.alive = true;
      it->second.changed_wall_s = WallNow();
    }
  }
};

StatusReader::StatusReader(Participant& participant, StatusChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

StatusReader::~StatusReader() = default;

std::optional<StatusMessage> StatusReader::Take(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    msg::Status s;
    eprosima::fastdds::dds::SampleInfo info;
    if (!impl_->reader.TakeNow(s, info)) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return std::nullopt;
      impl_->reader.raw()->wait_for_unread_message(ToDuration(left));
      continue;
    }
    if (s.type_version() != msg::STATUS_TYPE_VERSION) {
      impl_->reader.events().Report(
          EventKind::kSampleInvalid, impl_->options.topic,
          fmt::format("status from {} pid {}: type version {}, expected {}", s.host(), s.pid(),
                      s.type_version(), msg::STATUS_TYPE_VERSION));
      continue;
    }
    StatusMessage m = FromIdl(s);
    impl_->Heard(info, m.from);
    return m;
  }
}

std::vector<StatusWriterLiveliness> StatusReader::writers() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<StatusWriterLiveliness> out;
  out.reserve(impl_->writers.size());
  for (const auto& [guid, w] : impl_->writers) out.push_back(w);
  return out;
}

int StatusReader::alive_writers() const { return impl_->reader.listener().alive_writers(); }

int StatusReader::matched_writers() const { return impl_->reader.listener().matched().Get(); }

std::optional<StatusMessage> FindRival(StatusReader& reader, const ProcessIdentity& self,
                                       const std::function<bool(const StatusMessage&)>& match,
                                       std::chrono::milliseconds window) {
  const auto end = std::chrono::steady_clock::now() + window;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    auto s = reader.Take(left);
    if (s && (s->from.host != self.host || s->from.pid != self.pid) && match(*s)) return s;
  }
}

}  // namespace srmt::transport

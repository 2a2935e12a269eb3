// Counting, logging and forwarding of transport events.
#include "common/transport/transport_events.hpp"

#include <spdlog/spdlog.h>

#include "common/util/enum_names.hpp"
namespace srmt::transport {

namespace {

// In EventKind order.
constexpr const char* kEventKindNames[] = {"publication_matched",
                                           "subscription_matched",
                                           "offered_incompatible_qos",
                                           "requested_incompatible_qos",
                                           "sample_lost",
                                           "sample_rejected",
                                           "liveliness_lost",
                                           "liveliness_changed",
                                           "deadline_missed",
                                           "inconsistent_topic",
                                           "chunk_dropped",
                                           "sequence_gap",
                                           "sample_invalid"};
static_assert(std::size(kEventKindNames) == size_t(EventKind::kCount_), "an event kind unnamed");

}  // namespace

const char* EventKindName(EventKind kind) { return util::NameIn(kEventKindNames, kind, "unknown"); }

TransportEvents::TransportEvents(Handler handler) : handler_(std::move(handler)) {}

void TransportEvents::Report(EventKind kind, const std::string& topic, const std::string& detail,
                             int64_t count) {
  counts_[static_cast<size_t>(kind)].fetch_add(count, std::memory_order_relaxed);
  // A reader rejecting a sample on its resource limits is back-pressure at work: the reliable
  // writer keeps the sample and re-sends it (a real loss shows as kSampleLost).
  const bool informational =
      kind == EventKind::kPublicationMatched || kind == EventKind::kSubscriptionMatched ||
      kind == EventKind::kLivelinessChanged || kind == EventKind::kSampleRejected;
  if (informational) {
    spdlog::debug("dds {} on {}: {}", EventKindName(kind), topic, detail);
  } else {
    spdlog::warn("dds {} on {}: {}", EventKindName(kind), topic, detail);
  }
  if (handler_) {
    std::lock_guard lock(handler_mutex_);
    handler_(TransportEvent{kind, topic, detail});
  }
}

int64_t TransportEvents::Count(EventKind kind) const {
  return counts_[static_cast<size_t>(kind)].load(std::memory_order_relaxed);
}

}  // namespace srmt::transport

// Counting, logging and forwarding of transport events.
#include "common/transport/transport_events.hpp"

#include <spdlog/spdlog.h>

namespace srmt::transport {

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kPublicationMatched:
      return "publication_matched";
    case EventKind::kSubscriptionMatched:
      return "subscription_matched";
    case EventKind::kOfferedIncompatibleQos:
      return "offered_incompatible_qos";
    case EventKind::kRequestedIncompatibleQos:
      return "requested_incompatible_qos";
    case EventKind::kSampleLost:
      return "sample_lost";
    case EventKind::kSampleRejected:
      return "sample_rejected";
    case EventKind::kLivelinessLost:
      return "liveliness_lost";
    case EventKind::kLivelinessChanged:
      return "liveliness_changed";
    case EventKind::kDeadlineMissed:
      return "deadline_missed";
    case EventKind::kInconsistentTopic:
      return "inconsistent_topic";
    case EventKind::kChunkDropped:
      return "chunk_dropped";
    case EventKind::kSequenceGap:
      return "sequence_gap";
    case EventKind::kSampleInvalid:
      return "sample_invalid";
    case EventKind::kCount_:
      break;
  }
  return "unknown";
}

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

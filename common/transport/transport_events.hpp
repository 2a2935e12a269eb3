// What the DDS entities report (matches, incompatible QoS, lost samples, drops): counted,
// logged and handed to an optional handler, never swallowed.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace srmt::transport {

enum class EventKind {
  kPublicationMatched,        // a writer's matched-reader count changed
  kSubscriptionMatched,       // a reader's matched-writer count changed
  kOfferedIncompatibleQos,    // a writer found a reader it cannot serve
  kRequestedIncompatibleQos,  // a reader found a writer that cannot serve it
  kSampleLost,                // a reader will never see some sample
  kSampleRejected,            // a reader refused a sample for now (its resource limits; the
                              // reliable writer re-sends it: back-pressure, not loss)
  kLivelinessLost,            // this writer missed its own lease
  kLivelinessChanged,         // a reader saw writers become alive / not alive
  kDeadlineMissed,            // offered or requested deadline missed
  kInconsistentTopic,         // another participant has the topic with another type
  kChunkDropped,              // a trajectory chunk the writer gave up on (bound exceeded)
  kSequenceGap,               // a trajectory reader saw a (worker, env) sequence skip
  kSampleInvalid,             // a sample failed its check (type version, experiment, checksum)
  kCount_,
};

const char* EventKindName(EventKind kind);

struct TransportEvent {
  EventKind kind;
  std::string topic;
  std::string detail;
};

// Thread-safe: DDS listener threads report here. Problems are logged as warnings, matches,
// liveliness changes and rejections (back-pressure) at debug level; the handler (if any) runs on
// the reporting thread and must not block.
class TransportEvents {
 public:
  using Handler = std::function<void(const TransportEvent&)>;

  explicit TransportEvents(Handler handler = nullptr);

  void Report(EventKind kind, const std::string& topic, const std::string& detail,
              int64_t count = 1);
  // Total `count` reported for `kind` so far.
  int64_t Count(EventKind kind) const;

 private:
  Handler handler_;
  std::mutex handler_mutex_;
  std::array<std::atomic<int64_t>, static_cast<size_t>(EventKind::kCount_)> counts_{};
};

}  // namespace srmt::transport

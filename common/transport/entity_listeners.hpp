// Private to common/transport: listeners that report every writer/reader status to
// TransportEvents and keep matched counts for bounded waits.
#pragma once

#include <fastdds/rtps/common/Guid.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "common/transport/transport_events.hpp"

namespace srmt::transport {

// An endpoint's GUID: the 16 bytes of its instance handle (SampleInfo::publication_handle,
// a status's last_publication_handle).
using EndpointGuid = std::array<uint8_t, 16>;
inline EndpointGuid GuidOf(const eprosima::fastdds::dds::InstanceHandle_t& handle) {
  EndpointGuid guid{};
  for (size_t i = 0; i < guid.size(); ++i) guid[i] = handle.value[i];
  return guid;
}
// The same bytes from a local endpoint's own GUID (DataWriter::guid()): prefix, then entity id.
inline EndpointGuid GuidOf(const eprosima::fastrtps::rtps::GUID_t& g) {
  EndpointGuid guid{};
  for (size_t i = 0; i < 12; ++i) guid[i] = g.guidPrefix.value[i];
  for (size_t i = 0; i < 4; ++i) guid[12 + i] = g.entityId.value[i];
  return guid;
}

// Matched peers: their count, with a bounded wait for it to reach a value, and their GUIDs.
class MatchedCount {
 public:
  // A match status: the new count, and the peer that matched (change > 0) or left (< 0).
  void Set(int count, const EndpointGuid& peer, int change);
  int Get() const;
  // True when the count reached at least `n` within `timeout`.
  bool WaitAtLeast(int n, std::chrono::milliseconds timeout) const;
  // The GUIDs of the peers matched now.
  std::vector<EndpointGuid> Peers() const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  int count_ = 0;
  std::set<EndpointGuid> peers_;
};

class WriterListener : public eprosima::fastdds::dds::DataWriterListener {
 public:
  WriterListener(TransportEvents& events, std::string topic);

  void on_publication_matched(eprosima::fastdds::dds::DataWriter* writer,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  void on_offered_deadline_missed(
      eprosima::fastdds::dds::DataWriter* writer,
      const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& s) override;
  void on_offered_incompatible_qos(
      eprosima::fastdds::dds::DataWriter* writer,
      const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& s) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter* writer,
                          const eprosima::fastdds::dds::LivelinessLostStatus& s) override;

  const MatchedCount& matched() const { return matched_; }

 private:
  TransportEvents& events_;
  std::string topic_;
  MatchedCount matched_;
};

class ReaderListener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  // `on_data` (optional) runs on the DDS listener thread for every data-available event.
  ReaderListener(TransportEvents& events, std::string topic,
                 std::function<void(eprosima::fastdds::dds::DataReader*)> on_data = nullptr);

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader* reader,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader* reader,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;
  void on_sample_rejected(eprosima::fastdds::dds::DataReader* reader,
                          const eprosima::fastdds::dds::SampleRejectedStatus& s) override;
  void on_requested_incompatible_qos(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& s) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader* reader,
                      const eprosima::fastdds::dds::SampleLostStatus& s) override;

  const MatchedCount& matched() const { return matched_; }
  // Writers currently alive by their liveliness lease.
  int alive_writers() const { return alive_writers_.load(); }
  // Called (on the DDS thread) with the 16 GUID bytes of the writer whose liveliness changed
  // and whether it is now alive; set it before any writer can match.
  using WriterLivelinessHandler = std::function<void(const EndpointGuid&, bool)>;
  void set_on_writer_liveliness(WriterLivelinessHandler h);
  // Called (on the DDS thread) with the GUID bytes of a writer that no longer matches (its
  // participant was removed, e.g. after its lease, or it was deleted): the loss of a writer
  // that has no liveliness lease of its own. Set it before any writer can match.
  using WriterUnmatchedHandler = std::function<void(const EndpointGuid&)>;
  void set_on_writer_unmatched(WriterUnmatchedHandler h);

 private:
  TransportEvents& events_;
  std::string topic_;
  std::function<void(eprosima::fastdds::dds::DataReader*)> on_data_;
  MatchedCount matched_;
  std::atomic<int> alive_writers_{0};
  std::mutex handlers_mutex_;  // guards the two handlers below
  WriterLivelinessHandler on_writer_liveliness_;
  WriterUnmatchedHandler on_writer_unmatched_;
};

}  // namespace srmt::transport

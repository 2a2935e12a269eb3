// Writer/reader listeners: every status callback becomes a reported TransportEvent.
#include "common/transport/entity_listeners.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>

#include "common/util/enum_names.hpp"

namespace srmt::transport {

namespace dds = eprosima::fastdds::dds;

void MatchedCount::Set(int count, const EndpointGuid& peer, int change) {
  {
    std::lock_guard lock(mutex_);
    count_ = count;
    if (change > 0) peers_.insert(peer);
    if (change < 0) peers_.erase(peer);
  }
  changed_.notify_all();
}

int MatchedCount::Get() const {
  std::lock_guard lock(mutex_);
  return count_;
}

std::vector<EndpointGuid> MatchedCount::Peers() const {
  std::lock_guard lock(mutex_);
  return {peers_.begin(), peers_.end()};
}

bool MatchedCount::WaitAtLeast(int n, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return count_ >= n; });
}

namespace {

// The first policy id in an incompatible-QoS status, by name.
constexpr util::EnumName<dds::QosPolicyId_t> kPolicyNames[] = {
    {dds::DURABILITY_QOS_POLICY_ID, "durability"},
    {dds::DEADLINE_QOS_POLICY_ID, "deadline"},
    {dds::LIVELINESS_QOS_POLICY_ID, "liveliness"},
    {dds::RELIABILITY_QOS_POLICY_ID, "reliability"},
    {dds::OWNERSHIP_QOS_POLICY_ID, "ownership"},
    {dds::DESTINATIONORDER_QOS_POLICY_ID, "destination_order"},
    {dds::PRESENTATION_QOS_POLICY_ID, "presentation"},
    {dds::DATAREPRESENTATION_QOS_POLICY_ID, "data_representation"},
    {dds::DISABLEPOSITIVEACKS_QOS_POLICY_ID, "disable_positive_acks"}};

std::string PolicyName(dds::QosPolicyId_t id) {
  const char* name = util::NameIn(kPolicyNames, id, nullptr);
  return name ? std::string(name) : fmt::format("policy {}", static_cast<int>(id));
}

}  // namespace

WriterListener::WriterListener(TransportEvents& events, std::string topic)
    : events_(events), topic_(std::move(topic)) {}

void WriterListener::on_publication_matched(dds::DataWriter*,
                                            const dds::PublicationMatchedStatus& s) {
  matched_.Set(s.current_count, GuidOf(s.last_subscription_handle), s.current_count_change);
  events_.Report(EventKind::kPublicationMatched, topic_,
                 fmt::format("writer now matches {} reader(s)", s.current_count),
                 s.current_count_change > 0 ? s.current_count_change : 0);
}

void WriterListener::on_offered_deadline_missed(dds::DataWriter*,
                                                const dds::OfferedDeadlineMissedStatus& s) {
  events_.Report(EventKind::kDeadlineMissed, topic_,
                 fmt::format("writer missed its offered deadline ({} in total)", s.total_count),
                 s.total_count_change);
}

void WriterListener::on_offered_incompatible_qos(dds::DataWriter*,
                                                 const dds::OfferedIncompatibleQosStatus& s) {
  events_.Report(EventKind::kOfferedIncompatibleQos, topic_,
                 fmt::format("writer cannot serve a reader: incompatible {} ({} in total)",
                             PolicyName(s.last_policy_id), s.total_count),
                 s.total_count_change);
}

void WriterListener::on_liveliness_lost(dds::DataWriter*, const dds::LivelinessLostStatus& s) {
  events_.Report(EventKind::kLivelinessLost, topic_,
                 fmt::format("writer missed its liveliness lease ({} in total)", s.total_count),
                 s.total_count_change);
}

ReaderListener::ReaderListener(TransportEvents& events, std::string topic,
                               std::function<void(dds::DataReader*)> on_data)
    : events_(events), topic_(std::move(topic)), on_data_(std::move(on_data)) {}

void ReaderListener::on_data_available(dds::DataReader* reader) {
  if (on_data_) on_data_(reader);
}

void ReaderListener::on_subscription_matched(dds::DataReader*,
                                             const dds::SubscriptionMatchedStatus& s) {
  matched_.Set(s.current_count, GuidOf(s.last_publication_handle), s.current_count_change);
  events_.Report(EventKind::kSubscriptionMatched, topic_,
                 fmt::format("reader now matches {} writer(s)", s.current_count),
                 s.current_count_change > 0 ? s.current_count_change : 0);
  if (s.current_count_change < 0) {
    WriterUnmatchedHandler handler;
    {
      std::lock_guard lock(handlers_mutex_);
      handler = on_writer_unmatched_;
    }
    if (handler) handler(GuidOf(s.last_publication_handle));
  }
}

void ReaderListener::on_requested_deadline_missed(dds::DataReader*,
                                                  const dds::RequestedDeadlineMissedStatus& s) {
  events_.Report(EventKind::kDeadlineMissed, topic_,
                 fmt::format("reader missed its requested deadline ({} in total)", s.total_count),
                 s.total_count_change);
}

void ReaderListener::on_liveliness_changed(dds::DataReader*,
                                           const dds::LivelinessChangedStatus& s) {
  alive_writers_.store(s.alive_count);
  events_.Report(EventKind::kLivelinessChanged, topic_,
                 fmt::format("{} writer(s) alive, {} not alive", s.alive_count, s.not_alive_count),
                 s.not_alive_count_change > 0 ? s.not_alive_count_change : 0);
  WriterLivelinessHandler handler;
  {
    std::lock_guard lock(handlers_mutex_);
    handler = on_writer_liveliness_;
  }
  if (handler && (s.alive_count_change != 0 || s.not_alive_count_change != 0)) {
    handler(GuidOf(s.last_publication_handle), s.alive_count_change > 0);
  }
}

void ReaderListener::set_on_writer_liveliness(WriterLivelinessHandler h) {
  std::lock_guard lock(handlers_mutex_);
  on_writer_liveliness_ = std::move(h);
}

void ReaderListener::set_on_writer_unmatched(WriterUnmatchedHandler h) {
  std::lock_guard lock(handlers_mutex_);
  on_writer_unmatched_ = std::move(h);
}

void ReaderListener::on_sample_rejected(dds::DataReader*, const dds::SampleRejectedStatus& s) {
  events_.Report(EventKind::kSampleRejected, topic_,
                 fmt::format("reader rejected a sample (reason {}, {} in total)",
                             static_cast<int>(s.last_reason), s.total_count),
                 s.total_count_change);
}

void ReaderListener::on_requested_incompatible_qos(dds::DataReader*,
                                                   const dds::RequestedIncompatibleQosStatus& s) {
  events_.Report(EventKind::kRequestedIncompatibleQos, topic_,
                 fmt::format("reader cannot be served by a writer: incompatible {} ({} in total)",
                             PolicyName(s.last_policy_id), s.total_count),
                 s.total_count_change);
}

void ReaderListener::on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) {
  events_.Report(
      EventKind::kSampleLost, topic_,
      fmt::format("reader lost {} sample(s) ({} in total)", s.total_count_change, s.total_count),
      s.total_count_change);
}

}  // namespace srmt::transport

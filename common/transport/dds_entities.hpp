// Private to common/transport: a typed writer and reader over one topic, created from named
// profiles, with their listeners and bounded waits.
#pragma once

#include <fastrtps/types/TypesBase.h>

#include <chrono>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <memory>
#include <string>
#include <thread>

#include "common/transport/entity_listeners.hpp"
#include "common/transport/participant_impl.hpp"

namespace srmt::transport {

inline eprosima::fastrtps::Duration_t ToDuration(std::chrono::nanoseconds d) {
  const auto ns = d.count() < 0 ? 0 : d.count();
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                        static_cast<uint32_t>(ns % 1000000000));
}

// PubSubT: a fastddsgen TopicDataType whose sample type is PubSubT::type.
template <class PubSubT>
class DdsWriter {
 public:
  using Sample = typename PubSubT::type;

  DdsWriter(std::shared_ptr<ParticipantImpl> participant, const std::string& topic,
            const std::string& profile)
      : participant_(std::move(participant)),
        listener_(participant_->events(), topic),
        topic_(topic) {
    writer_ = participant_->CreateWriter(participant_->TopicFor(topic, new PubSubT()), profile,
                                         &listener_);
  }
  ~DdsWriter() { participant_->DeleteWriter(writer_); }
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;

  // RETCODE_TIMEOUT (or OUT_OF_RESOURCES) when the history stayed full for max_blocking_time.
  eprosima::fastrtps::types::ReturnCode_t Write(Sample& sample) {
    return writer_->write(&sample, eprosima::fastdds::dds::HANDLE_NIL);
  }
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) {
    return writer_->wait_for_acknowledgments(ToDuration(timeout)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  // Plain types only: a sample of the writer's own pool (with data-sharing, the shared-memory
  // sample the readers will read), uninitialised; nullptr when the pool has none free now
  // (*rc says why). Give it back with Write (which consumes it) or Discard.
  Sample* Loan(eprosima::fastrtps::types::ReturnCode_t* rc) {
    void* p = nullptr;
    *rc = writer_->loan_sample(p);
    return *rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ? static_cast<Sample*>(p)
                                                                      : nullptr;
  }
  int32_t HistoryDepth() const { return writer_->get_qos().history().depth; }
  // The pool a data-sharing writer loans from: max_samples (its history) + extra_samples.
  int32_t MaxSamples() const { return writer_->get_qos().resource_limits().max_samples; }
  int32_t ExtraSamples() const { return writer_->get_qos().resource_limits().extra_samples; }
  EndpointGuid Guid() const { return GuidOf(writer_->guid()); }
  // Drops every sample from the writer's history (readers keep what they already have).
  void ClearHistory() {
    size_t removed = 0;
    writer_->clear_history(&removed);
  }
  void Discard(Sample* sample) {
    void* p = sample;
    writer_->discard_loan(p);
  }
  const MatchedCount& matched() const { return listener_.matched(); }
  TransportEvents& events() { return participant_->events(); }
  const std::string& topic() const { return topic_; }

 private:
  std::shared_ptr<ParticipantImpl> participant_;
  WriterListener listener_;
  std::string topic_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

template <class PubSubT>
class DdsReader {
 public:
  using Sample = typename PubSubT::type;

  // `on_data` (optional) runs on the DDS listener thread when data is available.
  DdsReader(std::shared_ptr<ParticipantImpl> participant, const std::string& topic,
            const std::string& profile,
            std::function<void(eprosima::fastdds::dds::DataReader*)> on_data = nullptr)
      : participant_(std::move(participant)),
        listener_(participant_->events(), topic, std::move(on_data)),
        topic_(topic) {
    reader_ = participant_->CreateReader(participant_->TopicFor(topic, new PubSubT()), profile,
                                         &listener_);
  }
  ~DdsReader() { Detach(); }
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  // Takes the next valid sample into `sample`, waiting at most `timeout` for one.
  bool Take(Sample& sample, std::chrono::nanoseconds timeout) {
    if (reader_ == nullptr) {  // detached: nothing will come
      std::this_thread::sleep_for(timeout);
      return false;
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (TakeNow(sample)) return true;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      reader_->wait_for_unread_message(ToDuration(left));
    }
  }
  // Takes the next valid sample without waiting.
  bool TakeNow(Sample& sample) { return reader_ != nullptr && TakeNowFrom(reader_, sample); }
  // The same, with the sample's info (publication_handle: the writer's GUID).
  bool TakeNow(Sample& sample, eprosima::fastdds::dds::SampleInfo& info) {
    return reader_ != nullptr && TakeNowFrom(reader_, sample, &info);
  }
  // Deletes the DDS reader now (the destructor's job): from then on nothing is delivered, its
  // writers unmatch, and Take waits out its timeout. Not while another thread takes.
  void Detach() {
    if (reader_ == nullptr) return;
    participant_->DeleteReader(reader_);
    reader_ = nullptr;
  }
  // The same on a reader a listener callback was handed.
  static bool TakeNowFrom(eprosima::fastdds::dds::DataReader* reader, Sample& sample,
                          eprosima::fastdds::dds::SampleInfo* info_out = nullptr) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        if (info_out) *info_out = info;
        return true;
      }
    }
    return false;
  }
  // Plain types: every sample there is, in order, handed to `f(samples, infos, intact)` in
  // place, where intact(i) says (after f read sample i) whether the writer left it alone;
  // returned after f. False when there was none.
  template <class F>
  static bool TakeAllLoanedFrom(eprosima::fastdds::dds::DataReader* reader, F&& f) {
    using eprosima::fastrtps::types::ReturnCode_t;
    eprosima::fastdds::dds::LoanableSequence<Sample> samples;
    eprosima::fastdds::dds::SampleInfoSeq infos;
    if (reader->take(samples, infos) != ReturnCode_t::RETCODE_OK) return false;
    f(samples, infos, [&](int i) { return reader->is_sample_valid(&samples[i], &infos[i]); });
    reader->return_loan(samples, infos);
    return true;
  }
  ReaderListener& mutable_listener() { return listener_; }
  // Not after Detach.
  EndpointGuid Guid() const { return GuidOf(reader_->guid()); }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }
  const ReaderListener& listener() const { return listener_; }
  TransportEvents& events() { return participant_->events(); }
  const std::string& topic() const { return topic_; }

 private:
  std::shared_ptr<ParticipantImpl> participant_;
  ReaderListener listener_;
  std::string topic_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace srmt::transport

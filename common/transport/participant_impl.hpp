// Private to common/transport: the Fast DDS entities behind Participant.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <map>
#include <mutex>
#include <string>

#include "common/transport/participant.hpp"

namespace srmt::transport {

class ParticipantImpl {
 public:
  explicit ParticipantImpl(const ParticipantConfig& config);
  ~ParticipantImpl();

  // The topic of `name`, created (and its type registered) on first use. Takes ownership of
  // `type` (a fastddsgen PubSubType) when it registers it.
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& name,
                                          eprosima::fastdds::dds::TopicDataType* type);
  // Writers and readers with the QoS of a profile of the loaded file; throw on failure.
  eprosima::fastdds::dds::DataWriter* CreateWriter(eprosima::fastdds::dds::Topic* topic,
                                                   const std::string& profile,
                                                   eprosima::fastdds::dds::DataWriterListener* l);
  eprosima::fastdds::dds::DataReader* CreateReader(eprosima::fastdds::dds::Topic* topic,
                                                   const std::string& profile,
                                                   eprosima::fastdds::dds::DataReaderListener* l);
  // Whether the loaded profiles define a data_writer / data_reader profile of this name.
  // Whether the loaded files define `profile`; a *_zero_copy profile counts as undefined when
  // /dev/shm is too small for zero-copy pools (said once).
  bool HasWriterProfile(const std::string& profile) const;
  bool HasReaderProfile(const std::string& profile) const;
  void DeleteWriter(eprosima::fastdds::dds::DataWriter* writer);
  void DeleteReader(eprosima::fastdds::dds::DataReader* reader);

  int domain_id() const { return domain_id_; }
  TransportEvents& events() { return events_; }
  // How many of Fast DDS's statistics topics this participant has (publishes).
  int StatisticsTopicCount() const;

 private:
  // /dev/shm must hold the shared-memory transport's segment plus this, or the participant
  // goes over UDP; and the segment plus the zero-copy pools (a learner's weights pool and an
  // actor's chunk pool are up to 208 MiB each), or the channels take the CDR path.
  static constexpr uint64_t kShmHeadroomBytes = uint64_t(16) << 20;
  static constexpr uint64_t kZeroCopyPoolBytes = uint64_t(448) << 20;
  void FitSharedMemory(eprosima::fastdds::dds::DomainParticipantQos& qos,
                       const std::string& profile);
  // True (and said once) when `profile` is a zero-copy one the file defines but /dev/shm
  // cannot hold.
  bool ZeroCopyRefused(const std::string& profile, bool defined) const;

  bool zero_copy_allowed_ = true;
  std::string zero_copy_refusal_;
  mutable std::once_flag zero_copy_warned_;
  int domain_id_;
  TransportEvents events_;
  SharedMemoryIdReservation reservation_;  // released after the participant is deleted
  std::mutex mutex_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  int32_t rtps_id_ = -1;  // its participant id, in this process's registry while it lives
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace srmt::transport

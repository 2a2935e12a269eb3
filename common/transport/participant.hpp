// A DDS domain participant created from an XML profiles file (deploy/profiles/*.xml); the
// writers and readers of every topic are made from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/transport/topics.hpp"
#include "common/transport/transport_events.hpp"

namespace srmt::transport {

struct ParticipantConfig {
  // XML profiles file; empty: $SRMT_DDS_PROFILES, then $FASTRTPS_DEFAULT_PROFILES_FILE.
  std::string profiles_file;
  // Further profiles files loaded after it (e.g. test-only writer/reader profiles).
  std::vector<std::string> extra_profiles_files;
  std::string participant_profile = kParticipantProfile;
  // Used when the file has no `participant_profile` (e.g. kSmallParticipantProfile, which only
  // files with a shared-memory transport define); empty: that is an error.
  std::string participant_profile_fallback;
  int domain_id = 0;                  // one domain per experiment, 0..232
  std::string name = "srmt";          // shows in discovery tools
  TransportEvents::Handler on_event;  // optional, see TransportEvents
  // Fast DDS statistics topics this participant publishes (its `fastdds.statistics`
  // property): "" = none, "all" = every one (kAllStatisticsTopics), or a ';'-separated list of
  // names such as "HISTORY_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC". The FASTDDS_STATISTICS
  // environment variable adds to it (Fast DDS reads it itself).
  std::string statistics;
};

// Every statistics topic of Fast DDS 2.9 (DDS names "_fastdds_statistics_*").
inline constexpr const char* kAllStatisticsTopics =
    "HISTORY_LATENCY_TOPIC;NETWORK_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC;"
    "SUBSCRIPTION_THROUGHPUT_TOPIC;RTPS_SENT_TOPIC;RTPS_LOST_TOPIC;HEARTBEAT_COUNT_TOPIC;"
    "ACKNACK_COUNT_TOPIC;NACKFRAG_COUNT_TOPIC;GAP_COUNT_TOPIC;DATA_COUNT_TOPIC;"
    "RESENT_DATAS_TOPIC;SAMPLE_DATAS_TOPIC;PDP_PACKETS_TOPIC;EDP_PACKETS_TOPIC;"
    "DISCOVERY_TOPIC;PHYSICAL_DATA_TOPIC";

// Removes the Fast DDS shared-memory files that processes killed without cleaning up left in
// `shm_dir`: data-sharing pools (fast_datasharing_*), shared-memory transport segments
// (fastrtps_<id>, 128 MiB each with local.xml) and ports (fastrtps_port<N>), with their lock
// files (_el, _sl) and mutexes (sem.fastrtps_*_mutex), whole or damaged alike. A file goes with
// its group (the names of one segment or port) when every file of the group belongs to this
// user and is older than `min_age_s`, no process of this user maps any of them (/proc/*/maps; a
// live owner is a process of the files' user, whose maps can be read) and no live process holds
// the group's lock file. Removing the name of a dead writer's file does not unmap it from
// readers. Returns the names removed and adds their bytes to `*bytes`. Participants call it
// once per process at creation: a SIGKILLed process used to leave its 128 MiB segment for good,
// so a few kills filled a small /dev/shm; `fastdds shm clean` would remove the transport files
// but leaves the data-sharing pools alone.
std::vector<std::string> RemoveStaleSharedMemoryFiles(double min_age_s = 10.0,
                                                      const std::string& shm_dir = "/dev/shm",
                                                      uint64_t* bytes = nullptr);

// A participant id on `domain` whose Fast DDS shared-memory ports (/dev/shm/fastrtps_port<N>
// for the RTPS unicast ports N = 7410 + 250 domain + 2 id and N + 1) are unused, reserved for
// as long as the reservation lives: an exclusive lock on <shm_dir>/srmt_participant_d<domain>_
// id<id>.lock, so that processes starting at once (64 agents) take different ids. Unused: no
// such port files, or files of a process that died that no live process still maps or locks
// (those are removed first). id() is -1 when none of the first 120 ids is free (Fast DDS then
// picks, as it does by default). Why: a participant made on a killed process's port that
// another process still maps can stay deaf to that process for good (Fast DDS 2.9.1: an actor
// restarted after SIGKILLs on the port of a killed one got no weights from the learner in
// 30 s, 3 times in 4 runs of 12 kills; docs/transport.md#a-killed-peer). Participants whose
// profile has a shared-memory transport and no fixed id take one.
class SharedMemoryIdReservation {
 public:
  SharedMemoryIdReservation() = default;
  SharedMemoryIdReservation(int id, int fd) : id_(id), fd_(fd) {}
  ~SharedMemoryIdReservation();
  SharedMemoryIdReservation(SharedMemoryIdReservation&& other) noexcept;
  SharedMemoryIdReservation& operator=(SharedMemoryIdReservation&& other) noexcept;
  SharedMemoryIdReservation(const SharedMemoryIdReservation&) = delete;
  SharedMemoryIdReservation& operator=(const SharedMemoryIdReservation&) = delete;
  int id() const { return id_; }

 private:
  int id_ = -1;
  int fd_ = -1;
};
SharedMemoryIdReservation ReserveSharedMemoryParticipantId(int domain,
                                                           const std::string& shm_dir = "/dev/shm");

// The profiles file a config names, after the environment fallbacks; throws when none.
std::string ResolveProfilesFile(const std::string& profiles_file);

class ParticipantImpl;

// Owns the DDS participant, one publisher and one subscriber. Throws std::runtime_error when
// the profiles file does not load, names no such profile, or an entity cannot be created, and
// when another participant of this process used a different deployment profiles file (Fast
// DDS's profile registry is process-wide and every deployment file uses the same names).
// Writers and readers keep the participant alive until they are gone; destruction deletes
// every entity it still contains.
class Participant {
 public:
  explicit Participant(const ParticipantConfig& config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  TransportEvents& events();
  // Fast DDS statistics topics this participant publishes (0 unless ParticipantConfig::
  // statistics or FASTDDS_STATISTICS asked for them and the library has statistics built in).
  int statistics_topics() const;
  const std::shared_ptr<ParticipantImpl>& impl() const { return impl_; }

 private:
  std::shared_ptr<ParticipantImpl> impl_;
};

}  // namespace srmt::transport

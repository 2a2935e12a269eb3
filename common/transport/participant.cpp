// Participant creation from XML profiles, every entity checked on creation.
#include "common/transport/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>

#include "common/transport/participant_impl.hpp"
#include "common/transport/topics.hpp"

namespace srmt::transport {

namespace dds = eprosima::fastdds::dds;

namespace {

// Every /dev/shm file name (under `shm_dir`) some process we can look into maps.
std::set<std::string> MappedShmNames(const std::string& shm_dir) {
  namespace fs = std::filesystem;
  std::set<std::string> mapped;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc", ec)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(),
                                    [](unsigned char c) { return std::isdigit(c) != 0; })) {
      continue;
    }
    std::ifstream maps(entry.path() / "maps");
    if (!maps) continue;
    std::string line;
    while (std::getline(maps, line)) {
      const auto at = line.find(shm_dir + "/");
      if (at == std::string::npos) continue;
      std::string name = line.substr(at + shm_dir.size() + 1);
      if (const auto end = name.find(' '); end != std::string::npos) name.resize(end);
      mapped.insert(name);
    }
  }
  return mapped;
}

// True when a live process holds the port's lock file (Fast DDS's listener holds "_el" with
// flock while its port is open).
bool LockHeld(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // releases the lock if we took it
  return held;
}

}  // namespace

namespace {

// The group a Fast DDS file belongs to (the names of one segment, port or pool), or "" for a
// file that is not Fast DDS's: "sem.fastrtps_port7410_mutex", "fastrtps_port7410_el" ->
// "fastrtps_port7410"; a data-sharing file is its own group.
std::string FastDdsGroup(std::string name) {
  if (name.rfind("fast_datasharing_", 0) == 0) return name;
  if (name.rfind("sem.", 0) == 0) {
    name.erase(0, 4);
    if (name.size() <= 6 || name.compare(name.size() - 6, 6, "_mutex") != 0) return "";
    name.resize(name.size() - 6);
  }
  if (name.rfind("fastrtps_", 0) != 0) return "";
  for (const char* suffix : {"_el", "_sl"}) {
    if (name.size() > 3 && name.compare(name.size() - 3, 3, suffix) == 0)
      name.resize(name.size() - 3);
  }
  return name.size() > 9 ? name : "";
}

// The (domain, participant id) whose RTPS unicast port a group "fastrtps_port<N>" is
// (N = 7410 + 250 domain + 2 id, or one more); nullopt for other groups.
std::optional<std::pair<int, int>> ParticipantOfPort(const std::string& group) {
  constexpr std::string_view kPort = "fastrtps_port";
  if (group.rfind(kPort, 0) != 0) return std::nullopt;
  const std::string digits = group.substr(kPort.size());
  if (digits.empty() || digits.size() > 5 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return std::nullopt;
  }
  const int port = std::stoi(digits);
  if (port < 7410) return std::nullopt;
  const int domain = (port - 7400) / 250, offset = (port - 7400) % 250;
  if (offset < 10 || domain > 232) return std::nullopt;
  return std::make_pair(domain, (offset - 10) / 2);
}

// Participant id `id` on `domain` reserved for this process (an exclusive lock on its file in
// `shm_dir`, held as long as the result lives); id() -1 when another process holds it (or the
// file cannot be made).
SharedMemoryIdReservation ReserveParticipantId(int domain, int id, const std::string& shm_dir) {
  const std::string lock_file =
      (std::filesystem::path(shm_dir) / fmt::format("srmt_participant_d{}_id{}.lock", domain, id))
          .string();
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) return {};
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return {};
  }
  return {id, fd};
}

}  // namespace

std::vector<std::string> RemoveStaleSharedMemoryFiles(double min_age_s, const std::string& shm_dir,
                                                      uint64_t* bytes) {
  namespace fs = std::filesystem;
  const auto now = std::chrono::system_clock::now();
  // group -> its files; a group with any file too young or another user's is left whole.
  struct Seen {
    std::string name;
    uint64_t size;
    ino_t inode;
    time_t mtime;
  };
  std::map<std::string, std::vector<Seen>> groups;
  std::set<std::string> keep;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(shm_dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string group = FastDdsGroup(name);
    if (group.empty()) continue;
    struct stat st {};
    if (::lstat(entry.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
        st.st_uid != ::geteuid() ||
        std::chrono::duration<double>(now - std::chrono::system_clock::from_time_t(st.st_mtime))
                .count() < min_age_s) {
      keep.insert(group);
      continue;
    }
    groups[group].push_back({name, uint64_t(st.st_size), st.st_ino, st.st_mtime});
  }
  for (const std::string& g : keep) groups.erase(g);
  if (groups.empty()) return {};
  const std::set<std::string> mapped = MappedShmNames(shm_dir);
  std::vector<std::string> removed;
  for (const auto& [group, files] : groups) {
    const bool in_use = std::any_of(files.begin(), files.end(),
                                    [&](const Seen& f) { return mapped.count(f.name) != 0; }) ||
                        LockHeld((fs::path(shm_dir) / (group + "_el")).string()) ||
                        LockHeld((fs::path(shm_dir) / (group + "_sl")).string());
    if (in_use) continue;
    // A participant port's files are removed under that participant id's reservation: a
    // process reserving the id now (ReserveSharedMemoryParticipantId) makes its port files
    // afresh under the same names, which must not go with the dead one's.
    SharedMemoryIdReservation hold;
    if (const std::optional<std::pair<int, int>> owner = ParticipantOfPort(group)) {
      hold = ReserveParticipantId(owner->first, owner->second, shm_dir);
      if (hold.id() < 0) continue;  // reserved by a live process
    }
    for (const Seen& f : files) {
      // Still the file looked at (not one made since under its name).
      struct stat again {};
      const fs::path path = fs::path(shm_dir) / f.name;
      if (::lstat(path.c_str(), &again) != 0 || again.st_ino != f.inode ||
          again.st_mtime != f.mtime) {
        continue;
      }
      if (!fs::remove(path, ec)) continue;
      removed.push_back(f.name);
      if (bytes) *bytes += f.size;
    }
  }
  return removed;
}

SharedMemoryIdReservation::~SharedMemoryIdReservation() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

SharedMemoryIdReservation::SharedMemoryIdReservation(SharedMemoryIdReservation&& other) noexcept
    : id_(std::exchange(other.id_, -1)), fd_(std::exchange(other.fd_, -1)) {}

SharedMemoryIdReservation& SharedMemoryIdReservation::operator=(
    SharedMemoryIdReservation&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    id_ = std::exchange(other.id_, -1);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

namespace {
// Participant ids of this process's live participants: Fast DDS refuses a fixed id that another
// participant of the process has, in whatever domain ("RTPSParticipant with the same ID already
// exists"; seen: an actor's relay participant after its fleet participant took id 0).
std::mutex ids_mutex;
std::multiset<int32_t> ids_in_process;

bool IdInThisProcess(int id) {
  std::lock_guard lock(ids_mutex);
  return ids_in_process.count(id) != 0;
}

int32_t IdOf(const dds::DomainParticipant& p) {
  const auto& v = p.guid().guidPrefix.value;  // bytes 8..11: the id, little-endian
  return int32_t(uint32_t(v[8]) | uint32_t(v[9]) << 8 | uint32_t(v[10]) << 16 |
                 uint32_t(v[11]) << 24);
}
}  // namespace

SharedMemoryIdReservation ReserveSharedMemoryParticipantId(int domain, const std::string& shm_dir) {
  namespace fs = std::filesystem;
  std::set<std::string> mapped;
  bool scanned = false;
  for (int id = 0; id < 120; ++id) {
    if (IdInThisProcess(id)) continue;
    // First the reservation (another SRMT process starting now may be on this id), then the
    // ports (a process of any kind may hold them).
    SharedMemoryIdReservation reservation = ReserveParticipantId(domain, id, shm_dir);
    if (reservation.id() < 0) continue;
    if (!scanned) {
      mapped = MappedShmNames(shm_dir);
      scanned = true;
    }
    const int first = 7410 + 250 * domain + 2 * id;
    std::vector<std::string> files;
    bool in_use = false;
    for (int port : {first, first + 1}) {
      const std::string base = "fastrtps_port" + std::to_string(port);
      for (const std::string& name : {base, base + "_el", "sem." + base + "_mutex"}) {
        std::error_code ec;
        if (!fs::exists(fs::path(shm_dir) / name, ec)) continue;
        files.push_back(name);
        if (mapped.count(name) != 0) in_use = true;
      }
      if (LockHeld((fs::path(shm_dir) / (base + "_el")).string())) in_use = true;
    }
    if (in_use) continue;  // the reservation goes with it
    for (const std::string& name : files) {
      std::error_code ec;
      fs::remove(fs::path(shm_dir) / name, ec);
    }
    return reservation;
  }
  return {};
}

std::string ResolveProfilesFile(const std::string& profiles_file) {
  std::string file = profiles_file;
  for (const char* var : {"SRMT_DDS_PROFILES", "FASTRTPS_DEFAULT_PROFILES_FILE"}) {
    if (!file.empty()) break;
    if (const char* value = std::getenv(var); value != nullptr) file = value;
  }
  if (file.empty()) {
    throw std::runtime_error(
        "no Fast DDS profiles file: give --profile FILE (deploy/profiles/local.xml on one "
        "host, deploy/profiles/*.xml for others) or set SRMT_DDS_PROFILES");
  }
  if (!std::filesystem::is_regular_file(file)) {
    throw std::runtime_error(fmt::format("dds: profiles file {} does not exist", file));
  }
  return file;
}

namespace {

// Fast DDS keeps loaded profiles in one process-wide registry and every deployment file
// defines the same names, so a second deployment file would not replace the first: allow one.
void UseDeploymentFile(const std::string& file) {
  static std::mutex mutex;
  static std::string used;
  const std::string canonical = std::filesystem::canonical(file).string();
  std::lock_guard lock(mutex);
  if (used.empty()) used = canonical;
  if (used != canonical) {
    throw std::runtime_error(fmt::format(
        "dds: this process already uses profiles file {}; one deployment profiles file per "
        "process (profile names repeat across files), not also {}",
        used, canonical));
  }
}

}  // namespace

namespace {
std::once_flag stale_files_once;
}  // namespace

uint64_t FreeSharedMemoryBytes(const std::string& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return 0;
  return uint64_t(st.f_bavail) * uint64_t(st.f_frsize);
}

void ParticipantImpl::FitSharedMemory(dds::DomainParticipantQos& qos, const std::string& profile) {
  namespace rtps = eprosima::fastdds::rtps;
  auto& transports = qos.transport().user_transports;
  uint64_t segment = 0;
  for (const auto& t : transports) {
    if (auto shm = std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(t)) {
      segment += shm->segment_size();
    }
  }
  const uint64_t free = FreeSharedMemoryBytes("/dev/shm");
  constexpr uint64_t kMiB = uint64_t(1) << 20;
  if (segment > 0 && free < segment + kShmHeadroomBytes) {
    // Its segment would be made but not backed: the first write past what /dev/shm holds is a
    // SIGBUS. UDP instead (more copies, no signal).
    transports.erase(
        std::remove_if(transports.begin(), transports.end(),
                       [](const auto& t) {
                         return std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(t) !=
                                nullptr;
                       }),
        transports.end());
    const bool has_udp = std::any_of(transports.begin(), transports.end(), [](const auto& t) {
      return std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(t) != nullptr;
    });
    if (!has_udp) transports.push_back(std::make_shared<rtps::UDPv4TransportDescriptor>());
    zero_copy_allowed_ = false;
    fmt::print(stderr,
               "dds: /dev/shm has {} MiB free, less than the {} MiB the shared-memory transport "
               "of profile {} needs: using UDP instead, without zero-copy (enlarge /dev/shm, e.g. "
               "docker run --shm-size=1g)\n",
               free / kMiB, (segment + kShmHeadroomBytes) / kMiB, profile);
    return;
  }
  if (free < segment + kZeroCopyPoolBytes) {
    zero_copy_allowed_ = false;
    zero_copy_refusal_ = fmt::format(
        "dds: /dev/shm has {} MiB free, less than the {} MiB zero-copy pools may take: "
        "weights and chunks go the CDR path (enlarge /dev/shm, e.g. docker run --shm-size=1g)",
        free / kMiB, (segment + kZeroCopyPoolBytes) / kMiB);
  }
}

ParticipantImpl::ParticipantImpl(const ParticipantConfig& config)
    : domain_id_(config.domain_id), events_(config.on_event) {
  if (config.domain_id < 0 || config.domain_id > 232) {
    throw std::runtime_error(fmt::format("dds: domain id {} outside 0..232", config.domain_id));
  }
  const std::string file = ResolveProfilesFile(config.profiles_file);
  UseDeploymentFile(file);
  std::call_once(stale_files_once, [] {
    uint64_t bytes = 0;
    const auto removed = RemoveStaleSharedMemoryFiles(10.0, "/dev/shm", &bytes);
    if (!removed.empty()) {
      fmt::print(stderr,
                 "dds: removed {} Fast DDS file(s) ({:.1f} MiB) that dead processes left in "
                 "/dev/shm\n",
                 removed.size(), double(bytes) / double(1 << 20));
    }
  });
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: cannot load profiles file {}", file));
  }
  for (const std::string& extra : config.extra_profiles_files) {
    if (!std::filesystem::is_regular_file(extra) ||
        factory->load_XML_profiles_file(extra) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(fmt::format("dds: cannot load profiles file {}", extra));
    }
  }
  dds::DomainParticipantQos qos;
  std::string profile = config.participant_profile;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK &&
      !config.participant_profile_fallback.empty()) {
    profile = config.participant_profile_fallback;
  }
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(
        fmt::format("dds: profiles file {} has no participant profile {}", file, profile));
  }
  qos.name(config.name);
  FitSharedMemory(qos, profile);
  if (qos.wire_protocol().participant_id < 0) {
    const auto& transports = qos.transport().user_transports;
    const bool shared_memory = std::any_of(transports.begin(), transports.end(), [](auto& t) {
      return std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t) !=
             nullptr;
    });
    if (shared_memory) {
      reservation_ = ReserveSharedMemoryParticipantId(config.domain_id);
      qos.wire_protocol().participant_id = reservation_.id();
    }
  }
  if (!config.statistics.empty()) {
    const std::string topics =
        config.statistics == "all" ? std::string(kAllStatisticsTopics) : config.statistics;
    qos.properties().properties().emplace_back("fastdds.statistics", topics);
  }
  participant_ = factory->create_participant(config.domain_id, qos);
  if (participant_ == nullptr) {
    throw std::runtime_error(
        fmt::format("dds: cannot create participant {} (profile {}, domain {})", config.name,
                    profile, config.domain_id));
  }
  rtps_id_ = IdOf(*participant_);
  {
    std::lock_guard lock(ids_mutex);
    ids_in_process.insert(rtps_id_);
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("dds: cannot create publisher/subscriber");
  }
}

ParticipantImpl::~ParticipantImpl() {
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  std::lock_guard lock(ids_mutex);
  if (const auto it = ids_in_process.find(rtps_id_); it != ids_in_process.end())
    ids_in_process.erase(it);
}

dds::Topic* ParticipantImpl::TopicFor(const std::string& name, dds::TopicDataType* type) {
  std::lock_guard lock(mutex_);
  dds::TypeSupport support(type);  // owns `type` from here on
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const std::string type_name = support.get_type_name();
  if (participant_->find_type(type_name).empty() &&
      support.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: cannot register type {}", type_name));
  }
  dds::Topic* topic = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error(fmt::format("dds: cannot create topic {} ({})", name, type_name));
  }
  topics_.emplace(name, topic);
  return topic;
}

dds::DataWriter* ParticipantImpl::CreateWriter(dds::Topic* topic, const std::string& profile,
                                               dds::DataWriterListener* listener) {
  dds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: no data_writer profile {}", profile));
  }
  dds::DataWriter* writer =
      publisher_->create_datawriter(topic, qos, listener, dds::StatusMask::all());
  if (writer == nullptr) {
    throw std::runtime_error(
        fmt::format("dds: cannot create writer on {} with profile {}", topic->get_name(), profile));
  }
  return writer;
}

dds::DataReader* ParticipantImpl::CreateReader(dds::Topic* topic, const std::string& profile,
                                               dds::DataReaderListener* listener) {
  dds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: no data_reader profile {}", profile));
  }
  dds::DataReader* reader =
      subscriber_->create_datareader(topic, qos, listener, dds::StatusMask::all());
  if (reader == nullptr) {
    throw std::runtime_error(
        fmt::format("dds: cannot create reader on {} with profile {}", topic->get_name(), profile));
  }
  return reader;
}

bool ParticipantImpl::ZeroCopyRefused(const std::string& profile, bool defined) const {
  if (!defined || zero_copy_allowed_ || !profile.ends_with(kZeroCopySuffix)) return false;
  // Said only where the file does offer zero-copy (local.xml has no such profiles).
  std::call_once(zero_copy_warned_, [this] {
    if (!zero_copy_refusal_.empty()) fmt::print(stderr, "{}\n", zero_copy_refusal_);
  });
  return true;
}

bool ParticipantImpl::HasWriterProfile(const std::string& profile) const {
  dds::DataWriterQos qos;
  const bool defined =
      publisher_->get_datawriter_qos_from_profile(profile, qos) == ReturnCode_t::RETCODE_OK;
  return defined && !ZeroCopyRefused(profile, defined);
}

bool ParticipantImpl::HasReaderProfile(const std::string& profile) const {
  dds::DataReaderQos qos;
  const bool defined =
      subscriber_->get_datareader_qos_from_profile(profile, qos) == ReturnCode_t::RETCODE_OK;
  return defined && !ZeroCopyRefused(profile, defined);
}

void ParticipantImpl::DeleteWriter(dds::DataWriter* writer) {
  if (writer != nullptr) publisher_->delete_datawriter(writer);
}

void ParticipantImpl::DeleteReader(dds::DataReader* reader) {
  if (reader != nullptr) subscriber_->delete_datareader(reader);
}

Participant::Participant(const ParticipantConfig& config)
    : impl_(std::make_shared<ParticipantImpl>(config)) {}

Participant::~Participant() = default;

int Participant::domain_id() const { return impl_->domain_id(); }

TransportEvents& Participant::events() { return impl_->events(); }

int Participant::statistics_topics() const { return impl_->StatisticsTopicCount(); }

int ParticipantImpl::StatisticsTopicCount() const {
  int n = 0;
  for (const char* name :
       {"_fastdds_statistics_history2history_latency", "_fastdds_statistics_network_latency",
        "_fastdds_statistics_publication_throughput", "_fastdds_statistics_subscription_throughput",
        "_fastdds_statistics_rtps_sent", "_fastdds_statistics_rtps_lost",
        "_fastdds_statistics_resent_datas", "_fastdds_statistics_heartbeat_count",
        "_fastdds_statistics_acknack_count", "_fastdds_statistics_nackfrag_count",
        "_fastdds_statistics_gap_count", "_fastdds_statistics_data_count",
        "_fastdds_statistics_pdp_packets", "_fastdds_statistics_edp_packets",
        "_fastdds_statistics_discovered_entity", "_fastdds_statistics_sample_datas",
        "_fastdds_statistics_physical_data"}) {
    n += participant_->lookup_topicdescription(name) != nullptr;
  }
  return n;
}

}  // namespace srmt::transport
